"""Running the C compiler (the C backend's library, the FMU binaries), with one message when
there is none."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

from gantrytau.core import resources
from gantrytau.core.errors import UserError


# The flags that decide what the kinematics library computes (-std=c99 -O2 -ffp-contract=off and
# why): runtime/c/cflags.txt, the one list every build of the library takes (this module for the
# C backend, a machine folder and the FMUs; CMakeLists.txt, a machine folder's rendered
# CMakeLists.txt and the Makefile read the same file). A plain file rather than a Python
# constant, so that CMake and make read it as it is.
CFLAGS_FILE = resources.folder("runtime") / "c" / "cflags.txt"


def read_cflags(path: Path = CFLAGS_FILE) -> tuple[str, ...]:
    """The flags of a flags file: its lines that begin with "-" (the same rule as CMake's and make's)."""
    return tuple(line.strip() for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("-"))


CFLAGS = read_cflags()
# the C backend's and a machine folder's shared library: the flags, and the build's own (warnings)
LIBRARY_CFLAGS = (*CFLAGS, "-fPIC", "-shared", "-pthread", "-Wall", "-Wextra", "-Werror")


class CompilerMissing(UserError):
    """No C compiler where CC points (default gcc)."""


def c_compiler() -> str:
    return os.environ.get("CC", "gcc")


def run_compiler(arguments: list[str], what: str, cwd=None) -> subprocess.CompletedProcess:
    """Run `$CC arguments...` for `what`; a CompilerMissing naming CC and the way out if the
    compiler cannot be started (a compile error is the caller's to report)."""
    compiler = c_compiler()
    try:
        return subprocess.run([compiler, *arguments], capture_output=True, text=True, cwd=cwd)
    except OSError as error:
        raise CompilerMissing(
            f"{what} needs a C99 compiler, and CC={compiler!r} cannot be run ({error.strerror or error}): "
            "install gcc or clang (Debian/Ubuntu: apt install gcc) or point CC at one; "
            "for kinematics without a compiler use --backend python") from None
