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
import struct
import tempfile
import threading
import weakref
from functools import lru_cache
from pathlib import Path

import numpy as np

from gantrytau.core import abi
from gantrytau.core import resources
from gantrytau.core.compiler import CFLAGS_FILE, LIBRARY_CFLAGS, run_compiler
from gantrytau.core.cpus import available_cpus
from gantrytau.core.errors import UserError
from gantrytau.kinematics.limit_margins import Marked, Refused
from gantrytau.machine import default_kernels as kernels
from gantrytau.machine.machine import DEFAULT_C_HEADERS, DEFAULT_C_SOURCES, GENERATED_C, RUNTIME_C, check_same_geometry  # noqa: F401 (GENERATED_C, RUNTIME_C: the places the tests and benchmarks build from)

# the default machine's C (one list, the machine's): the library's name hashes every file of it
C_SOURCES, C_HEADERS = DEFAULT_C_SOURCES, DEFAULT_C_HEADERS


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
_Solution = STRUCTURES["gt_solution"]
_Dynamics = STRUCTURES["gt_dynamics"]


_OPAQUES = {o.name for opaques in abi.OPAQUES.values() for o in opaques}


def _argument_type(param: abi.Param):
    if param.type in _OPAQUES:  # a pointer to one: a void pointer here
        return ctypes.c_void_p
    base = _SCALARS.get(param.type) or STRUCTURES[param.type]
    if param.shape:
        return ctypes.POINTER(_array(base, param.shape[1:]))  # an array argument is a pointer to its rows
    return ctypes.POINTER(base) if param.pointer else base


# what -D makes of a library without the machine's limits: the mechanism's kinematics alone
UNLIMITED = ("-DGT_HAS_LIMITS=0",)


def library_identity(sources=C_SOURCES, headers=C_HEADERS, defines=()) -> str:
    """A hash of the C the library is compiled from (names and bytes, and any -D) and of the flags
    file: its file name carries it, so a changed source or flag is never served by a library built
    before the change. The wheel build (CMakeLists.txt) names the packaged library with the same
    hash. Not the compiler: a library is built once per identity, with whichever CC is set."""
    digest = hashlib.sha256()
    for path in (*sources, *headers, CFLAGS_FILE):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for define in defines:  # none: the identity it always had
        digest.update(define.encode() + b"\0")
    return digest.hexdigest()[:16]


def library_name(identity: str) -> str:
    return f"libgantrytau-{identity}.so"


def build_library(folder: Path | None = None, defines=(), sources=C_SOURCES, headers=C_HEADERS) -> Path:
    """Compile a machine's C (default: the default machine's) into folder (default: the user
    cache, outside the installed package), once per source identity, and return its path."""
    folder = resources.cache_folder("lib") if folder is None else folder
    target = folder / library_name(library_identity(sources, headers, defines))
    if target.exists():
        return target
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(dir=folder, suffix=".so")
    except OSError as error:
        raise UserError(f"the C backend is compiled into {folder}, which cannot be written "
                        f"({error.strerror or error}): point {resources.CACHE_VARIABLE} at a writable folder, "
                        "or use --backend python") from None
    os.close(fd)
    arguments = [*LIBRARY_CFLAGS, *defines, "-I", str(Path(headers[0]).parent), *map(str, sources), "-o", temporary, "-lm"]
    try:
        result = run_compiler(arguments, "the C backend")
        if result.returncode != 0:
            raise CBackendError(f"building the C backend failed:\n{' '.join(result.args)}\n{result.stderr}")
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return target


def default_library() -> Path:
    """The packaged library when it was compiled from the sources at hand (always so in an
    installed wheel), else one compiled into the cache (a checkout whose C was changed)."""
    packaged = resources.prebuilt() / library_name(library_identity())
    return packaged if packaged.is_file() else build_library()


class CLibrary:
    """One machine's compiled library, bound through the interface table; the same functions,
    with the same return values, as the Python backend."""

    def __init__(self, path: Path, geometry_hash: str, where: str):
        self.path = Path(path)
        try:
            library = ctypes.CDLL(str(self.path))
        except OSError as error:
            raise CBackendError(f"{where}: cannot load the library {self.path} ({error})") from None
        for functions in abi.FUNCTIONS.values():
            for declared in functions:
                function = getattr(library, declared.name)
                function.argtypes = [_argument_type(p) for p in declared.params]
                function.restype = ctypes.c_char_p if declared.returns == "const char *" else ctypes.c_int
        check_same_geometry(library.gt_geometry_hash().decode(), f"{where} ({self.path.name})", geometry_hash)
        self.library = library
        self._gt_ik, self._gt_ik_track = library.gt_ik, library.gt_ik_track
        self._scratch = _Scratch()
        self._pools, self._pools_lock = {}, threading.Lock()
        # not at exit: a daemon thread may still be in a batch there, and sleeping workers do
        # not hold the process up
        weakref.finalize(self, _stop_pools, library, self._pools).atexit = False
        _LIBRARIES.add(self)

    def _pool(self, threads: int):
        """The library's gt_pool of this many threads, started at the first batch that asks for it
        and kept (its workers asleep between calls); None for one thread, more than the CPUs, or
        where none starts. A forked child starts its own (_forget_pools_in_child)."""
        threads = min(threads, abi.BATCH_MAX_THREADS)  # C makes no more
        if not 2 <= threads <= available_cpus():  # no idle threads kept past one per CPU
            return None
        with self._pools_lock:
            if threads not in self._pools:
                self._pools[threads] = _start_pool(self.library, threads)
            return self._pools[threads].pool

    def _on_threads(self, name: str, threads: int, before: tuple, after: tuple) -> None:
        """gt_<name>(*before, threads, *after), on the library's pool of that many threads when
        there is one (gt_pool_<name>: the same results, without starting threads)."""
        pool = self._pool(int(threads))
        if pool is None:
            status = getattr(self.library, "gt_" + name)(*before, int(threads), *after)
        else:
            status = getattr(self.library, "gt_pool_" + name)(pool, *before, *after)
        _batch_call(status, "gt_" + name)

    def beta_roots(self, pose5):
        beta, q3 = (ctypes.c_double * abi.MAX_BETA_ROOTS)(), (ctypes.c_double * abi.MAX_BETA_ROOTS)()
        count = ctypes.c_int()
        status = self.library.gt_beta_roots(_doubles(pose5, 5), beta, q3, ctypes.byref(count))
        return status, [(beta[i], q3[i]) for i in range(count.value)]

    def ik_all(self, pose5):
        solutions = (_Solution * abi.MAX_SOLUTIONS)()
        count, link = ctypes.c_int(), ctypes.c_int()
        status = self.library.gt_ik_all(_doubles(pose5, 5), solutions, ctypes.byref(count), ctypes.byref(link))
        chosen = solutions[:count.value]
        return status, link.value, Marked(map(_solution_tuple, chosen), ((s.limit, s.excess) for s in chosen))

    def ik(self, pose5, mode=0):
        # the scalar hot path (the API's budget is 2 us over the C call): this thread's scratch
        # objects, passed as they are (ctypes takes their address), the pose copied in
        scratch = self._scratch
        scratch.pose[:] = pose5
        status = self._gt_ik(scratch.pose, int(mode), scratch.solution, scratch.link)
        return _answer(status, scratch)

    def ik_track(self, pose5, mode, beta_previous):
        scratch = self._scratch
        scratch.pose[:] = pose5
        status = self._gt_ik_track(scratch.pose, int(mode), float(beta_previous), scratch.solution, scratch.link)
        return _answer(status, scratch)

    def _given(self, beta, q):
        """A gt_solution of (beta, q) with the cosines and sines this thread's last IK kept: the C
        uses them only where they are this pose's and this beta's exactly (gt_solution.trig_angles),
        so the answer is the same as for the IK's own solution, with no sine computed again."""
        last = self._scratch.solution
        solution = _Solution(float(beta), _doubles(q, 5), 0)
        solution.trig, solution.trig_angles = last.trig, last.trig_angles
        return solution

    def limit_margins(self, pose5, beta, q):
        solution = self._given(beta, q)
        margins = (ctypes.c_double * abi.LIMIT_COUNT)()
        status = self.library.gt_limit_margins(_doubles(pose5, 5), ctypes.byref(solution), margins, None)
        return status, list(margins)

    def jacobians(self, pose5, beta, q):
        solution = self._given(beta, q)
        j5, j6 = (ctypes.c_double * 25)(), (ctypes.c_double * 30)()
        status = self.library.gt_jacobians(_doubles(pose5, 5), ctypes.byref(solution), j5, j6)
        return status, [list(j5[5 * r:5 * r + 5]) for r in range(5)], [list(j6[6 * r:6 * r + 6]) for r in range(5)]

    def link_velocities(self, pose5, beta, q, rates5):
        solution = self._given(beta, q)
        beta_dot, q_dot, length_rate = ctypes.c_double(), (ctypes.c_double * 5)(), (ctypes.c_double * 6)()
        platform, base, angular = ((ctypes.c_double * 18)() for _ in range(3))
        status = self.library.gt_link_velocities(_doubles(pose5, 5), ctypes.byref(solution), _doubles(rates5, 5),
                                                 ctypes.byref(beta_dot), q_dot, platform, base, angular, length_rate)
        rows = [[list(v[3 * r:3 * r + 3]) for r in range(6)] for v in (platform, base, angular)]
        return (status, beta_dot.value, list(q_dot), *rows, list(length_rate))

    def inverse_dynamics(self, pose5, rates5, accels5, mode, inertial, tubes, gravity):
        """gt_inverse_dynamics: (status, link, gt_dynamics): the principal IK of the mode, then as
        inverse_dynamics_at."""
        result, link = _Dynamics(), ctypes.c_int()
        status = self.library.gt_inverse_dynamics(_doubles(pose5, 5), _doubles(rates5, 5), _doubles(accels5, 5),
                                                  int(mode), _doubles(inertial, 21), _doubles(tubes, 4),
                                                  _doubles(gravity, 3), ctypes.byref(result), ctypes.byref(link))
        return status, link.value, result

    def inverse_dynamics_at(self, pose5, beta, q, rates5, accels5, inertial, tubes, gravity):
        """gt_inverse_dynamics_at at a solution (beta, q) of pose5: (status, gt_dynamics) with beta,
        q, beta_dot, q_dot, beta_ddot, q_ddot and force."""
        solution, result = self._given(beta, q), _Dynamics()
        status = self.library.gt_inverse_dynamics_at(_doubles(pose5, 5), ctypes.byref(solution), _doubles(rates5, 5),
                                                     _doubles(accels5, 5), _doubles(inertial, 21), _doubles(tubes, 4),
                                                     _doubles(gravity, 3), ctypes.byref(result))
        return status, result

    def inverse_dynamics_regressor_at(self, pose5, beta, q, rates5, accels5, tubes, gravity):
        """gt_inverse_dynamics_regressor_at: (status, Y as a 5 x 21 numpy array), force = Y pi."""
        solution, regressor = self._given(beta, q), (ctypes.c_double * 105)()
        status = self.library.gt_inverse_dynamics_regressor_at(_doubles(pose5, 5), ctypes.byref(solution),
                                                               _doubles(rates5, 5), _doubles(accels5, 5),
                                                               _doubles(tubes, 4), _doubles(gravity, 3), regressor)
        return status, np.array(regressor[:]).reshape(5, 21)

    def forward_dynamics(self, guess6, q, q_dot, tau, inertial, tubes, gravity, rotor_inertia, viscous, coulomb,
                         v_band, gain):
        """gt_forward_dynamics: (status, pose6, q_ddot, M_q (5 x 5 numpy), b_q) of the state (q, q_dot)
        under the motor torques tau, the pose by FK from guess6 (None: the home pose)."""
        pose6, q_ddot, m_q, b_q = (ctypes.c_double * 6)(), (ctypes.c_double * 5)(), (ctypes.c_double * 25)(), \
            (ctypes.c_double * 5)()
        guess = None if guess6 is None else _doubles(guess6, 6)
        status = self.library.gt_forward_dynamics(guess, _doubles(q, 5), _doubles(q_dot, 5), _doubles(tau, 5),
                                                  _doubles(inertial, 21), _doubles(tubes, 4), _doubles(gravity, 3),
                                                  _doubles(rotor_inertia, 5), _doubles(viscous, 5),
                                                  _doubles(coulomb, 5), float(v_band), _doubles(gain, 5), pose6,
                                                  q_ddot, m_q, b_q)
        return status, list(pose6), list(q_ddot), np.array(m_q[:]).reshape(5, 5), list(b_q)

    def constraints(self, pose6, q):
        phi, dpose, dq = (ctypes.c_double * 6)(), (ctypes.c_double * 36)(), (ctypes.c_double * 30)()
        status = self.library.gt_constraints(_doubles(pose6, 6), _doubles(q, 5), phi, dpose, dq)
        return (status, list(phi), [list(dpose[6 * r:6 * r + 6]) for r in range(6)],
                [list(dq[5 * r:5 * r + 5]) for r in range(6)])

    def fk(self, q, guess6=None):
        pose, iterations = (ctypes.c_double * 6)(), ctypes.c_int()
        guess = _doubles(guess6, 6) if guess6 is not None else None
        status = self.library.gt_fk(_doubles(q, 5), guess, pose, ctypes.byref(iterations))
        return status, list(pose), iterations.value

    # batches: C-contiguous float64 arrays (N, 5) or (N, 6) in, new arrays out; ctypes releases
    # the GIL for the C call
    def ik_batch(self, poses, mode, threads):
        n = len(poses)
        solutions, status, link = np.zeros(n, SOLUTION_DTYPE), np.zeros(n, STATUS_DTYPE), np.zeros(n, STATUS_DTYPE)
        self._on_threads("ik_batch", threads, (_rows_pointer(poses, 5), n, int(mode)),
                         (_solutions_pointer(solutions), _int_pointer(status), _int_pointer(link)))
        return solutions, status, link

    def ik_all_batch(self, poses, threads):
        n = len(poses)
        solutions = np.zeros((n, abi.MAX_SOLUTIONS), SOLUTION_DTYPE)
        count, status, link = (np.zeros(n, STATUS_DTYPE) for _ in range(3))
        self._on_threads("ik_all_batch", threads, (_rows_pointer(poses, 5), n),
                         (_solutions_pointer(solutions), _int_pointer(count), _int_pointer(status), _int_pointer(link)))
        return solutions, count, status, link

    def ik_track_batch(self, poses, mode, beta_start):
        n = len(poses)
        solutions, status, link = np.zeros(n, SOLUTION_DTYPE), np.zeros(n, STATUS_DTYPE), np.zeros(n, STATUS_DTYPE)
        _batch_call(self.library.gt_ik_track_batch(_rows_pointer(poses, 5), n, int(mode), float(beta_start),
                                                   _solutions_pointer(solutions), _int_pointer(status),
                                                   _int_pointer(link)), "gt_ik_track_batch")
        return solutions, status, link

    def jacobians_batch(self, poses, solutions, threads, with_j5x6=True):
        n = len(poses)
        j5, status = np.zeros((n, 5, 5)), np.zeros(n, STATUS_DTYPE)
        j6 = np.zeros((n, 5, 6)) if with_j5x6 else None
        self._on_threads("jacobians_batch", threads, (_rows_pointer(poses, 5), _solutions_pointer(solutions), n),
                         (_rows_pointer(j5, 25), None if j6 is None else _rows_pointer(j6, 30), _int_pointer(status)))
        return j5, j6, status

    def limit_margins_batch(self, poses, solutions, threads):
        n = len(poses)
        margins, status = np.zeros((n, abi.LIMIT_COUNT)), np.zeros(n, STATUS_DTYPE)
        self._on_threads("limit_margins_batch", threads, (_rows_pointer(poses, 5), _solutions_pointer(solutions), n),
                         (_rows_pointer(margins, abi.LIMIT_COUNT), _int_pointer(status)))
        return margins, status

    def fk_track_batch(self, q, guess6):
        n = len(q)
        poses6, iterations, status = np.zeros((n, 6)), np.zeros(n, STATUS_DTYPE), np.zeros(n, STATUS_DTYPE)
        guess = None if guess6 is None else _doubles(guess6, 6)
        _batch_call(self.library.gt_fk_track_batch(_rows_pointer(q, 5), n, guess, _rows_pointer(poses6, 6),
                                                   _int_pointer(iterations), _int_pointer(status)),
                    "gt_fk_track_batch")
        return poses6, iterations, status

    def constraints_batch(self, poses6, q, threads):
        n = len(q)
        phi, dpose, dq, status = np.zeros((n, 6)), np.zeros((n, 6, 6)), np.zeros((n, 6, 5)), np.zeros(n, STATUS_DTYPE)
        self._on_threads("constraints_batch", threads, (_rows_pointer(poses6, 6), _rows_pointer(q, 5), n),
                         (_rows_pointer(phi, 6), _rows_pointer(dpose, 36), _rows_pointer(dq, 30), _int_pointer(status)))
        return phi, dpose, dq, status


@lru_cache(maxsize=1)
def default() -> CLibrary:
    """The default machine's library (generated/c/gantrytau.h's geometry)."""
    return CLibrary(default_library(), kernels.GEOMETRY_HASH, "the C library of the default machine")


@lru_cache(maxsize=None)
def unlimited(sources=C_SOURCES, headers=C_HEADERS, geometry_hash=kernels.GEOMETRY_HASH) -> CLibrary:
    """A machine's library built without its limits (-DGT_HAS_LIMITS=0; compiled into the cache,
    so it needs a C compiler): the mechanism's kinematics, for studies beyond the machine's limits."""
    return CLibrary(build_library(defines=UNLIMITED, sources=sources, headers=headers), geometry_hash,
                    "the C library without limits")


_DOUBLES = {size: ctypes.c_double * size for size in (3, 4, 5, 6, 21)}
_BETA_AND_Q = struct.Struct("6d").unpack_from   # gt_solution begins with beta and q[5]
if (_Solution.beta.offset, _Solution.q.offset, _Solution.q.size) != (0, 8, 40):
    raise ImportError("gt_solution (gantrytau/abi.py) no longer begins with beta and q[5]: update _BETA_AND_Q")


class _Scratch(threading.local):
    """The scalar IK's C arguments, made once per thread."""

    def __init__(self):
        self.pose, self.solution, self.link = _DOUBLES[5](), _Solution(), ctypes.c_int()


def _doubles(values, size):
    array = _DOUBLES[size]()
    try:
        array[:] = values
    except ValueError:
        raise ValueError(f"expected {size} values, got {len(values)}") from None
    return array


def _solution_tuple(solution: _Solution):
    values = _BETA_AND_Q(solution)
    return (values[0], values[1:], solution.mode)


_PAST_LIMIT = frozenset(abi.STATUS[name] for name in ("joint_limit", "collision"))


def _answer(status, scratch):
    """A single-solution IK's (status, link, solution or None), with the limit past which a
    solution was refused (limit_check.Refused)."""
    if status == 0:
        return status, scratch.link.value, _solution_tuple(scratch.solution)
    if status in _PAST_LIMIT:
        return Refused(status, scratch.link.value, scratch.solution.limit, scratch.solution.excess)
    return status, scratch.link.value, None


# the default machine's functions, for gantrytau.api and the tests
def beta_roots(pose5):
    return default().beta_roots(pose5)


def ik_all(pose5):
    return default().ik_all(pose5)


def ik(pose5, mode=0):
    return default().ik(pose5, mode)


def ik_track(pose5, mode, beta_previous):
    return default().ik_track(pose5, mode, beta_previous)


def jacobians(pose5, beta, q):
    return default().jacobians(pose5, beta, q)


def link_velocities(pose5, beta, q, rates5):
    return default().link_velocities(pose5, beta, q, rates5)


def constraints(pose6, q):
    return default().constraints(pose6, q)


def inverse_dynamics(pose5, rates5, accels5, mode, inertial, tubes, gravity):
    return default().inverse_dynamics(pose5, rates5, accels5, mode, inertial, tubes, gravity)


def inverse_dynamics_at(pose5, beta, q, rates5, accels5, inertial, tubes, gravity):
    return default().inverse_dynamics_at(pose5, beta, q, rates5, accels5, inertial, tubes, gravity)


def fk(q, guess6=None):
    return default().fk(q, guess6)


def forward_dynamics(guess6, q, q_dot, tau, inertial, tubes, gravity, rotor_inertia, viscous, coulomb, v_band, gain):
    return default().forward_dynamics(guess6, q, q_dot, tau, inertial, tubes, gravity, rotor_inertia, viscous,
                                      coulomb, v_band, gain)


__all__ = ["beta_roots", "ik_all", "ik", "ik_track", "jacobians", "link_velocities", "constraints", "fk",
           "inverse_dynamics", "inverse_dynamics_at", "forward_dynamics", "build_library", "CLibrary"]


# ---------------------------------------------------------------- batches (numpy arrays in and out)

SOLUTION_DTYPE = np.dtype(_Solution)   # gt_solution's layout, from the same table
STATUS_DTYPE = np.dtype(ctypes.c_int)


def _rows_pointer(array, width):
    """A pointer to the rows of a C-contiguous float64 (N, width...) array, as the batch functions take."""
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double * width))


def _solutions_pointer(array):
    """A pointer to the rows of a gt_solution array: (N,) or (N, MAX_SOLUTIONS)."""
    return array.ctypes.data_as(ctypes.POINTER(_array(_Solution, array.shape[1:])))


def _int_pointer(array):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_int))


class _Pool:
    """A started gt_pool: its address (None where it would not start) and the memory it lives in."""

    ALIGNMENT = 16  # what the C asks for (any scalar's) on the platforms built for, or more

    def __init__(self, memory=None, address=None):
        self.memory, self.pool = memory, address


def _start_pool(library, threads: int) -> _Pool:
    size = ctypes.c_int()
    if library.gt_pool_size(threads, ctypes.byref(size)) != abi.STATUS["ok"]:
        return _Pool()
    memory = ctypes.create_string_buffer(size.value + _Pool.ALIGNMENT)  # aligned by hand below
    address = ctypes.addressof(memory)
    address += -address % _Pool.ALIGNMENT
    if library.gt_pool_start(address, size.value, threads) != abi.STATUS["ok"]:
        return _Pool()  # remembered: not tried again at every batch
    return _Pool(memory, ctypes.c_void_p(address))


def _stop_pools(library, pools: dict) -> None:
    """Ends the workers of a library's pools (this process's: a forked child's are cleared)."""
    for pool in list(pools.values()):
        if pool.pool is not None:
            library.gt_pool_stop(pool.pool)
    pools.clear()


# every library's pools are its parent's in a forked child, whose threads are not in it (a
# batch on them would wait for ever): the child forgets them, and its lock, which another
# thread may have held at the fork
_LIBRARIES: weakref.WeakSet = weakref.WeakSet()


def _forget_pools_in_child() -> None:
    for library in list(_LIBRARIES):
        library._pools_lock = threading.Lock()
        library._pools.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pools_in_child)


def _batch_call(status: int, name: str) -> None:
    if status != abi.STATUS["ok"]:  # the arrays are made here, so only a bug can get here
        raise CBackendError(f"{name} refused its arguments ({abi.STATUS_NAMES[status]})")


