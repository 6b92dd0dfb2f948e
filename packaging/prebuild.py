"""The wheel build's Python steps (CMakeLists.txt calls them), run from the sources with nothing
installed: `identity` prints the hash the default machine's library is named by (the same
gantrytau.kinematics.c_backend.library_identity that looks it up at run time), `fmus DIR` builds the
default machine's four FMUs into DIR (the compiler is $CC, which CMake sets to its own)."""
from __future__ import annotations

import sys
from pathlib import Path

TREE = Path(__file__).resolve().parent.parent


def main(argv: list[str]) -> int:
    sys.path.insert(0, str(TREE))  # the package's import path is its file path: the tree is importable
    if argv == ["identity"]:
        from gantrytau.kinematics.c_backend import library_identity

        print(library_identity(), end="")
        return 0
    if len(argv) == 2 and argv[0] == "fmus":
        from gantrytau.fmu.build import build_all

        for path in build_all(Path(argv[1])):
            print(f"built {path.name}")
        return 0
    print("usage: prebuild.py identity | fmus DIR", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
