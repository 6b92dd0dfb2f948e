#!/usr/bin/env bash
# The package as a user gets it (CI runs this): the sdist, the wheel built from that sdist alone,
# the wheel installed into a fresh venv, and from a folder outside the checkout:
#   - the default machine with no C compiler (CC points at nothing): ik, cosim --json, the API;
#     nothing is built at run time and nothing is written into site-packages;
#   - `gantrytau generate` for a changed geometry, then that folder through --machine, a CMake
#     build and install of it, and a C program linked against it by find_package and pkg-config.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
python=${PYTHON:-python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
step() { printf '== %s\n' "$*"; }

step "sdist, and the wheel from it"
"$repo/.venv/bin/python" -m build --outdir "$work/dist" "$repo" > "$work/build.log" 2>&1 || { tail -40 "$work/build.log"; exit 1; }
ls "$work/dist"

step "a fresh venv with the wheel"
"$python" -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check "$work"/dist/*.whl
bin="$work/venv/bin"
site=$("$bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
touch "$work/installed"
cd "$work"   # outside the checkout
export GANTRYTAU_CACHE="$work/cache"

step "the default machine without a compiler"
CC=/nonexistent/cc "$bin/gantrytau" ik 1.2 0.8 1.0 0 0 --json | tee ik.json
"$bin/python" -c "import json; r = json.load(open('ik.json')); assert r['status'] == 'ok' and len(r['solutions'][0]['q']) == 5, r"
CC=/nonexistent/cc "$bin/gantrytau" cosim --json | tee cosim.json
"$bin/python" -c "import json; r = json.load(open('cosim.json')); assert r['max_tcp_error_m'] < 1e-3, r"
CC=/nonexistent/cc "$bin/python" - <<'PY'
from gantrytau import __version__
from gantrytau.api import Kinematics
for backend in ("c", "python"):
    result = Kinematics(backend).ik((1.2, 0.8, 1.0, 0.0, 0.0))
    assert result.status == "ok", result
print("API ok, gantrytau", __version__)
PY
test ! -e "$work/cache" || { echo "built at run time: $(ls -R "$work/cache")"; exit 1; }
written=$(find "$site" -newer "$work/installed" -type f -not -path '*/__pycache__/*')
test -z "$written" || { echo "written into site-packages: $written"; exit 1; }

step "your own machine: generate, --machine, CMake, find_package, pkg-config"
"$bin/python" -c "from gantrytau.geometry import DEFAULT_GEOMETRY_FILE; print(DEFAULT_GEOMETRY_FILE.read_text().replace('length = 1.25', 'length = 1.26'), end='')" > longer.toml
"$bin/gantrytau" generate --geometry longer.toml --out machine
"$bin/gantrytau" --machine machine ik 0.6542 0.7964 1.0886 0 0 --json | tee machine_ik.json
"$bin/gantrytau" --machine machine cosim --json
cmake -S machine -B machine-build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build machine-build > /dev/null
cmake --install machine-build --prefix prefix > /dev/null
cmake -S "$repo/packaging/consumer" -B consumer -DCMAKE_PREFIX_PATH="$work/prefix" > /dev/null
cmake --build consumer > /dev/null
./consumer/consumer | tee by_cmake.txt
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$repo/packaging/consumer/main.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs --static gantrytau) \
  -Wl,-rpath,"$work/prefix/lib" -o by_pkg_config
./by_pkg_config | tee by_pkg_config.txt
"$bin/python" - <<'PY'
import json
ik = json.load(open("machine_ik.json"))["solutions"][0]
for name in ("by_cmake.txt", "by_pkg_config.txt"):
    status, _, beta, *q = open(name).read().split()
    assert status == "ok" and abs(float(beta) - ik["beta"]) < 1e-12, (name, beta, ik)
    assert max(abs(float(a) - b) for a, b in zip(q, ik["q"])) < 1e-12, (name, q, ik)
print("the linked C programs agree with `gantrytau --machine machine ik`")
PY
step "installed package checked"
