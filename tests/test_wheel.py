"""The package as pip gives it: the sdist holds the whole source tree, the wheel built from that
sdist alone holds every resource and the default machine's compiled library and FMUs (and no
stray build products), and the installed wheel runs the default machine from another folder
with no C compiler, building nothing and writing nothing into site-packages."""
import json
import os
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

# the capacity test of tests/test_abi.py runs this suite in a copy that is no git checkout: the
# package is built and checked from the tree itself
pytestmark = pytest.mark.skipif(os.environ.get("GANTRYTAU_CAPACITY_COPY") == "1", reason="runs on the tree itself")

ROOT = Path(__file__).resolve().parent.parent
RESOURCES = {  # folder in the repository -> where the wheel holds it
    "geometry": "gantrytau/resources/geometry", "paths": "gantrytau/resources/paths",
    "templates": "gantrytau/resources/templates", "runtime": "gantrytau/resources/runtime",
    "generated": "gantrytau/resources/generated", "fmu": "gantrytau/resources/fmu", "gantrytau": "gantrytau",
}
FMUS = [f"gantrytau/prebuilt/fmu/GantryTau{model}-fmi{fmi}.fmu" for model in ("Controller", "Plant", "DynamicPlant") for fmi in (2, 3)]


def _tracked() -> list[str]:
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout.splitlines()
    return [name for name in listed if (ROOT / name).is_file()]


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """The sdist, and the wheel `python -m build` makes from it (not from the checkout)."""
    out = tmp_path_factory.mktemp("dist")
    result = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    (sdist,), (wheel,) = out.glob("*.tar.gz"), out.glob("*.whl")
    return sdist, wheel


def test_the_wheel_is_for_this_platform_and_any_python_3(dist):
    _, wheel = dist
    assert wheel.name.endswith("-py3-none-linux_x86_64.whl"), wheel.name


def test_the_wheel_holds_every_resource_and_the_prebuilt_default_machine(dist):
    from gantrytau.kinematics.c_backend import library_identity

    _, wheel = dist
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in _tracked():
        folder, _, rest = name.partition("/")
        if folder in RESOURCES and not name.endswith(".pyc"):
            assert f"{RESOURCES[folder]}/{rest}" in names, f"{name} is not in the wheel"
    assert f"gantrytau/prebuilt/libgantrytau-{library_identity()}.so" in names
    assert set(FMUS) <= names


def test_the_wheel_holds_nothing_else(dist):
    """No tests, build trees, byte code or copies: the package, its metadata and what CMake built."""
    from gantrytau.kinematics.c_backend import library_identity

    _, wheel = dist
    expected = {f"{RESOURCES[name.partition('/')[0]]}/{name.partition('/')[2]}" for name in _tracked()
                if name.partition("/")[0] in RESOURCES}
    expected |= {f"gantrytau/prebuilt/libgantrytau-{library_identity()}.so", *FMUS}
    stray = sorted(n for n in zipfile.ZipFile(wheel).namelist() if n not in expected and ".dist-info/" not in n)
    assert stray == []


def test_the_sdist_holds_the_whole_source_tree_and_no_build_products(dist):
    sdist, _ = dist
    with tarfile.open(sdist) as archive:
        names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
    missing = sorted(set(_tracked()) - names)
    assert missing == []
    assert not [n for n in names if n.startswith(("build/", ".venv/")) or "__pycache__" in n]


@pytest.fixture(scope="module")
def installed(dist, tmp_path_factory):
    """The wheel installed alone into a venv of its own; the dependencies come from this venv's
    site-packages as a plain path (so this checkout's editable install is not in play)."""
    _, wheel = dist
    venv = tmp_path_factory.mktemp("installed") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps",
                    "--disable-pip-version-check", str(wheel)], check=True)
    purelib = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                  capture_output=True, text=True, check=True).stdout.strip())
    site_packages = [p for p in sys.path if p.endswith("site-packages")]
    (purelib / "dependencies.pth").write_text("\n".join(site_packages) + "\n")
    return python, purelib


def _run(installed, tmp_path, *arguments):
    python, _ = installed
    env = dict(os.environ, CC=str(tmp_path / "no-compiler"), GANTRYTAU_CACHE=str(tmp_path / "cache"))
    env.pop("PYTHONPATH", None)
    return subprocess.run([str(python), *arguments], cwd=tmp_path, env=env, capture_output=True, text=True)


def test_the_installed_wheel_runs_the_default_machine_without_a_compiler(installed, tmp_path):
    _, purelib = installed
    before = {p: p.stat().st_mtime_ns for p in purelib.rglob("*") if "__pycache__" not in p.parts}
    ik = _run(installed, tmp_path, "-m", "gantrytau.cli", "ik", "1.2", "0.8", "1.0", "0", "0", "--json")
    assert ik.returncode == 0, ik.stderr
    assert json.loads(ik.stdout)["status"] == "ok"
    api = _run(installed, tmp_path, "-c", "import gantrytau, gantrytau.api as a; "
               "print(gantrytau.__file__, a.Kinematics('c').ik((1.2, 0.8, 1.0, 0, 0)).status)")
    assert api.returncode == 0, api.stderr
    location, status = api.stdout.split()
    assert location.startswith(str(purelib)) and status == "ok"
    cosim = _run(installed, tmp_path, "-m", "gantrytau.cli", "cosim", "--json", "--fmi", "3")
    assert cosim.returncode == 0, cosim.stderr
    assert json.loads(cosim.stdout)["max_tcp_error_m"] <= 100e-6  # the target the built FMUs are held to (test_fmu.py)
    assert not (tmp_path / "cache").exists()  # the packaged library and FMUs served: nothing was built
    after = {p: p.stat().st_mtime_ns for p in purelib.rglob("*") if "__pycache__" not in p.parts}
    assert after == before  # nothing written into the installed package


def test_the_installed_wheel_refuses_to_regenerate_into_itself(installed, tmp_path):
    result = _run(installed, tmp_path, "-m", "gantrytau.cli", "regenerate")
    assert result.returncode == 2 and "give --output DIR" in result.stderr and "gantrytau generate" in result.stderr
