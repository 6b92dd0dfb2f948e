"""The C library (runtime/c with the generated headers), built as a shared library and called
through ctypes.

It offers the same functions, with the same return values, as the pure-Python backend
(gantrytau.solver), so either can stand behind gantrytau.api. The ctypes structures and
signatures are built from the interface table (gantrytau/abi.py) that the C headers are
generated from, so the binding cannot drift from the C; tests/test_abi.py compares the layouts
with the compiler's. The library's file name carries a hash of its sources: a regenerated
source can never be served by a stale library.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import tempfile
from functools import lru_cache
from pathlib import Path

from . import abi
from .compiler import run_compiler
from .machine import check_same_geometry
from .path_program import PathProgram, PathProgramError

ROOT = Path(__file__).resolve().parent.parent
RUNTIME_C = ROOT / "runtime" / "c"
GENERATED_C = ROOT / "generated" / "c"
C_SOURCES = (RUNTIME_C / "gantrytau.c", RUNTIME_C / "gantrytau_path.c")
C_HEADERS = tuple(GENERATED_C / name for name in ("gantrytau.h", "gantrytau_path.h", "gantrytau_kernels.h"))
BUILD = ROOT / "build" / "lib"
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror")


class CBackendError(RuntimeError):
    pass


# ---------------------------------------------------------------- the table as ctypes

_SCALARS = {"double": ctypes.c_double, "int": ctypes.c_int, "gt_status": ctypes.c_int}


def _size(dimension) -> int:
    return dimension if isinstance(dimension, int) else getattr(abi, dimension)


def _array(base, shape):
    for dimension in reversed(shape):
        base = base * _size(dimension)
    return base


def _structures() -> dict[str, type]:
    types = {}
    for structs in abi.STRUCTS.values():
        for struct in structs:
            fields = [(f.name, _array(_SCALARS.get(f.type) or types[f.type], f.shape)) for f in struct.fields]
            types[struct.name] = type(struct.name, (ctypes.Structure,), {"_fields_": fields})
    return types


STRUCTURES = _structures()
_Solution, _PathOptions, _Path = (STRUCTURES[n] for n in ("gt_solution", "gt_path_options", "gt_path"))


def _argument_type(param: abi.Param):
    base = _SCALARS.get(param.type) or STRUCTURES[param.type]
    if param.shape:
        return ctypes.POINTER(_array(base, param.shape[1:]))  # an array argument is a pointer to its rows
    return ctypes.POINTER(base) if param.pointer else base


def _source_hash() -> str:
    digest = hashlib.sha256()
    for path in C_SOURCES + C_HEADERS:
        digest.update(path.read_bytes())
    digest.update(" ".join(CFLAGS).encode())
    return digest.hexdigest()[:16]


def build_library() -> Path:
    """Compile the C into build/lib (once per source hash) and return its path."""
    target = BUILD / f"libgantrytau-{_source_hash()}.so"
    if target.exists():
        return target
    BUILD.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(dir=BUILD, suffix=".so")
    os.close(fd)
    arguments = [*CFLAGS, "-I", str(GENERATED_C), *map(str, C_SOURCES), "-o", temporary, "-lm"]
    try:
        result = run_compiler(arguments, "the C backend")
        if result.returncode != 0:
            raise CBackendError(f"building the C backend failed:\n{' '.join(result.args)}\n{result.stderr}")
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return target


@lru_cache(maxsize=1)
def _library() -> ctypes.CDLL:
    path = build_library()
    library = ctypes.CDLL(str(path))
    for functions in abi.FUNCTIONS.values():
        for declared in functions:
            function = getattr(library, declared.name)
            function.argtypes = [_argument_type(p) for p in declared.params]
            function.restype = ctypes.c_char_p if declared.returns == "const char *" else ctypes.c_int
    check_same_geometry(library.gt_geometry_hash().decode(), f"the C library {path.name} (generated/c/gantrytau.h)")
    return library


class CTrajectory:
    """A path planned by the C planner; evaluate(t) as gantrytau.planner's trajectories."""

    def __init__(self, program, seed_compatible=None, tstep=0.01):
        library = _library()
        use_seed = program.seed_compatible if seed_compatible is None else seed_compatible
        try:
            if any(len(m) != 7 for m in program.moves):
                raise ValueError("a move has 7 values")
            moves = ((ctypes.c_double * 7) * len(program.moves))(*[(ctypes.c_double * 7)(*m) for m in program.moves])
            options = _PathOptions(program.ori_speed, program.ori_accel, program.max_accel, int(use_seed), tstep)
            loops = ctypes.c_int(program.loops).value
            if loops != program.loops:
                raise ValueError("loops beyond an int")
        except (TypeError, ValueError, OverflowError):
            status = abi.STATUS["invalid_input"]   # what C cannot even be given
        else:
            self._path = _Path()
            status = library.gt_path_plan(moves, len(program.moves), loops, ctypes.byref(options),
                                          ctypes.byref(self._path))
        if status != 0:
            # the Python planner checks the same in the same arithmetic, and names the move and field
            from .planner import make_trajectory
            reason = ""
            try:
                make_trajectory(program, use_seed, tstep)
            except PathProgramError as error:
                reason = ": " + str(error).removeprefix(f"{program.name}: ")
            raise PathProgramError(f"{program.name}: the C planner refused the path "
                                   f"({abi.STATUS_NAMES[status]}){reason}")
        self.total_time = self._path.total_time
        self.clipped_zones = self._path.clipped_zones
        self.slowed_moves = self._path.slowed_moves
        self._pose, self._velocity, self._acceleration = ((ctypes.c_double * 5)() for _ in range(3))
        self._move = ctypes.c_int()

    def evaluate(self, t):
        """(pose, velocity, acceleration) at t; a ValueError for a t that is not finite."""
        status = _library().gt_path_evaluate(ctypes.byref(self._path), float(t), self._pose, self._velocity,
                                             self._acceleration, ctypes.byref(self._move))
        if status != 0:
            raise ValueError(f"gt_path_evaluate at t = {t!r}: {abi.STATUS_NAMES[status]}")
        return tuple(self._pose), tuple(self._velocity), tuple(self._acceleration)

    def move_at(self, t):
        self.evaluate(t)
        return self._move.value


def _doubles(values, size):
    values = [float(v) for v in values]
    if len(values) != size:
        raise ValueError(f"expected {size} values, got {len(values)}")
    return (ctypes.c_double * size)(*values)


def _solution_tuple(solution: _Solution):
    return (solution.beta, list(solution.q), solution.mode)


def beta_roots(pose5):
    beta, q3, count = (ctypes.c_double * abi.MAX_BETA_ROOTS)(), (ctypes.c_double * abi.MAX_BETA_ROOTS)(), ctypes.c_int()
    status = _library().gt_beta_roots(_doubles(pose5, 5), beta, q3, ctypes.byref(count))
    return status, [(beta[i], q3[i]) for i in range(count.value)]


def ik_all(pose5):
    solutions = (_Solution * abi.MAX_SOLUTIONS)()
    count, link = ctypes.c_int(), ctypes.c_int()
    status = _library().gt_ik_all(_doubles(pose5, 5), solutions, ctypes.byref(count), ctypes.byref(link))
    return status, link.value, [_solution_tuple(solutions[i]) for i in range(count.value)]


def ik(pose5, mode=0):
    solution, link = _Solution(), ctypes.c_int()
    status = _library().gt_ik(_doubles(pose5, 5), int(mode), ctypes.byref(solution), ctypes.byref(link))
    return status, link.value, (_solution_tuple(solution) if status == 0 else None)


def ik_track(pose5, mode, beta_previous):
    solution, link = _Solution(), ctypes.c_int()
    status = _library().gt_ik_track(_doubles(pose5, 5), int(mode), float(beta_previous), ctypes.byref(solution),
                                    ctypes.byref(link))
    return status, link.value, (_solution_tuple(solution) if status == 0 else None)


def jacobians(pose5, beta, q):
    solution = _Solution(float(beta), _doubles(q, 5), 0)
    j5, j6 = (ctypes.c_double * 25)(), (ctypes.c_double * 30)()
    status = _library().gt_jacobians(_doubles(pose5, 5), ctypes.byref(solution), j5, j6)
    return status, [list(j5[5 * r:5 * r + 5]) for r in range(5)], [list(j6[6 * r:6 * r + 6]) for r in range(5)]


def constraints(pose6, q):
    phi, dpose, dq = (ctypes.c_double * 6)(), (ctypes.c_double * 36)(), (ctypes.c_double * 30)()
    status = _library().gt_constraints(_doubles(pose6, 6), _doubles(q, 5), phi, dpose, dq)
    return status, list(phi), [list(dpose[6 * r:6 * r + 6]) for r in range(6)], [list(dq[5 * r:5 * r + 5]) for r in range(6)]


def fk(q, guess6=None):
    pose, iterations = (ctypes.c_double * 6)(), ctypes.c_int()
    guess = _doubles(guess6, 6) if guess6 is not None else None
    status = _library().gt_fk(_doubles(q, 5), guess, pose, ctypes.byref(iterations))
    return status, list(pose), iterations.value


__all__ = ["beta_roots", "ik_all", "ik", "ik_track", "jacobians", "constraints", "fk", "build_library"]
