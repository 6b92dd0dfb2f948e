"""Running the C compiler (the C backend's library, the FMU binaries), with one message when
there is none."""
from __future__ import annotations

import os
import subprocess

from gantrytau.core.errors import UserError


# The kinematics library's flags (the C backend's, a machine folder's). -ffp-contract=off: a
# compiler that fuses a * b + c into one FMA (clang by default, gcc outside ISO mode, wherever the
# machine has FMA: aarch64, or x86 with -march) rounds once where the Python twin rounds twice,
# and their results would no longer be the same bit for bit.
LIBRARY_CFLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-fPIC", "-shared", "-pthread", "-Wall", "-Wextra", "-Werror")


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
