#!/usr/bin/env bash
# fmi-sim 0.7.0 (Rust), a third FMU tool for the tests, built into build/tools where cargo can
# build it. Its bindgen needs libclang (here from the PyPI libclang wheel) and a C stddef.h (gcc's).
# Optional: where it cannot be built this says why, and the tests that use it skip.
set -uo pipefail
cd "$(dirname "$0")/.."
TOOL=build/tools/bin/fmi-sim
if [ -x "$TOOL" ]; then echo "fmi-sim: $TOOL"; exit 0; fi
if ! command -v cargo > /dev/null; then echo "fmi-sim: no cargo on this machine; its tests skip"; exit 0; fi
if ! .venv/bin/pip install --quiet --disable-pip-version-check libclang==18.1.1; then
  echo "fmi-sim: libclang cannot be installed; its tests skip"; exit 0
fi
LIBCLANG_PATH=$(.venv/bin/python -c "import clang, os; print(os.path.join(os.path.dirname(clang.__file__), 'native'))")
STDDEF_DIR=$(dirname "$(gcc -print-file-name=include/stddef.h)")
mkdir -p build
if LIBCLANG_PATH="$LIBCLANG_PATH" BINDGEN_EXTRA_CLANG_ARGS="-I$STDDEF_DIR" timeout 600 \
    cargo install fmi-sim --version 0.7.0 --locked --root build/tools > build/fmi-sim-build.log 2>&1; then
  echo "fmi-sim: built $TOOL"
else
  echo "fmi-sim: the build failed (build/fmi-sim-build.log ends below); its tests skip"
  tail -5 build/fmi-sim-build.log
fi
exit 0
