"""make bench (issues 10 and 26): this project's entry points beside the peers a user would pick instead.

Same process per language, same 1000 reachable poses, interleaved: each of 21 repeats runs every
entry once over all poses, in turn, and each figure is the median over the repeats, in ns per
pose. Before any timing, every peer is checked to give our answers to 1e-9; the run stops,
naming the first that does not.

C, timed in C (bench/peers/harness.c, gcc -O2, the thread's CPU clock), beside:
  the seed's way        expanded SymPy coefficients printed by SymPy's C printer, the companion
                        matrix's eigenvalues by LAPACK (scipy-openblas32) -- bench/peers/seed.c
  its strongest form    the same expansion with one SymPy CSE over the nine coefficients, the roots
                        by GSL's gsl_poly_complex_solve -- bench/peers/seed_gsl.c; the issue-10
                        targets of the full IK are stated against it. Needs GSL (gsl-config;
                        apt-get install libgsl-dev): without it, its rows say skipped.
  CasADi's own C        Newton on the generated D/E residual and Jacobian; the generated J5x5
                        and J5x6 -- bench/peers/casadi_newton.c
  each generated kernel with its op count, and a multiply-add loop: the machine's ops per ns.
Python, timed in Python: numpy.roots (the seed's way in Python), Kinematics("c" | "python").ik,
Kinematics("c").ik_batch.

Then the inverse dynamics beside CasADi's C of an independent derivation (bench/dynamics_bench.py,
issue 28 item 8), on the same poses: results.json's "dynamics", results.md's last section.

Writes bench/results.json and bench/results.md (the tables docs/benchmarks.md includes).
"""
from __future__ import annotations

import datetime
import json
import math
import os
import platform
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np
import scipy_openblas32
import sympy as sp
from sympy.codegen.rewriting import create_expand_pow_optimization

from gantrytau.core.compiler import CFLAGS
from gantrytau.kinematics.api import Kinematics
from gantrytau.kinematics.c_backend import C_SOURCES, GENERATED_C
from gantrytau.codegen.expressions import count_ops
from gantrytau.derive import casadi_model
from gantrytau.derive import w_polynomial
from gantrytau.derive.kernel_expressions import TRIG_POSE
from gantrytau.machine import default_kernels as kernels
from gantrytau.model.geometry import load_geometry

BENCH = Path(__file__).resolve().parent
BUILD = BENCH.parent / "build" / "peers"
N_POSES, REPEATS, TOLERANCE = 1000, 21, 1e-9
# poses around the home pose (0.6542, 0.7964, 1.0886, 0, 0): X, Y, Z in m, alpha, gamma in rad
POSE_BOX = ((0.6, 1.7), (0.70, 0.90), (0.74, 1.10), (-0.25, 0.25), (-0.25, 0.25))
# tracking starts from the pose 1 ms before, at 50 mm/s along a line
TRACKING_STEP = 0.050 * 0.001
TRACKING_DIRECTION = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)
REAL_ROOT = 1e-7  # as bench/peers/seed.c: an eigenvalue with a smaller imaginary part is real
TIME_LIMIT = 300.0  # s, the whole run
BIG_BATCH = 50  # the 1000 poses 50 times over: a batch where sharing it among threads pays
GSL_MISSING = ("GSL not found (no gsl-config): the seed's way with GSL is not timed; "
               "apt-get install libgsl-dev, then make bench again")


# ---------------------------------------------------------------- the poses and our answers

def reachable_poses(kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(poses (N, 5), the poses 1 ms before (N, 5), our principal answers (N, 6): beta, q)."""
    rng = np.random.default_rng(10)
    low, high = np.array(POSE_BOX).T
    poses, previous, answers = [], [], []
    while len(poses) < N_POSES:
        pose = rng.uniform(low, high)
        before = pose.copy()
        before[:3] -= TRACKING_STEP * TRACKING_DIRECTION
        result, result_before = kinematics.ik(pose), kinematics.ik(before)
        if result.status != "ok" or result_before.status != "ok":
            continue
        solution = result.solutions[0]
        if kinematics.jacobians_at(pose, solution.beta, solution.q)[0] != "ok":
            continue
        poses.append(pose)
        previous.append(before)
        answers.append((solution.beta, *solution.q))
    return np.array(poses), np.array(previous), np.array(answers)


# ---------------------------------------------------------------- the peers' code

def seed_coefficients(geometry) -> list:
    """c0..c8 of P(W) expanded into monomials of the pose, as the seed's Maple had them."""
    return [sp.expand(c) for c in w_polynomial.w_poly_coefficients(geometry)]


def seed_cse(expanded: list) -> tuple[list, list]:
    """The expanded coefficients' common subexpressions, one SymPy CSE over the nine, as
    bench/op_counts.py counts them: (temporaries, the nine reduced)."""
    return sp.cse(expanded, symbols=sp.numbered_symbols("t"), order="canonical")


def cse_ops(temporaries: list, reduced: list) -> int:
    return sum(count_ops(e) for _, e in temporaries) + sum(count_ops(e) for e in reduced)


def sympy_count_ops(temporaries: list, reduced: list) -> int:
    """SymPy's own count (x**n one operation), for comparison with figures counted so."""
    return sum(sp.count_ops(e) for _, e in temporaries) + sum(sp.count_ops(e) for e in reduced)


def pose_symbols(expanded: list) -> list[sp.Symbol]:
    """The kernels' pose inputs the expanded coefficients use (X cancels out of them)."""
    return [s for s in TRIG_POSE if any(c.has(s) for c in expanded)]


def as_products_of(expressions: list):
    """x**n written as products (gcc makes pow(x, n) a call for n > 2)."""
    highest = max((int(p.exp) for e in expressions for p in e.atoms(sp.Pow)), default=2)
    return create_expand_pow_optimization(highest)


def seed_coefficients_c(expanded: list) -> str:
    """SymPy's C printer, no CSE."""
    as_products = as_products_of(expanded)
    lines = [f"    const double {s} = pose[GT_POSE_{s.name.upper()}];" for s in pose_symbols(expanded)]
    lines += [f"    c[{k}] = {sp.ccode(as_products(c))};" for k, c in enumerate(expanded)]
    return ("/* c0..c8 of P(W), expanded into monomials of the pose: written by bench/peers.py */\n"
            "static void seed_w_coefficients(const double pose[9], double c[9])\n{\n" + "\n".join(lines) + "\n}\n")


def seed_cse_coefficients_c(expanded: list, temporaries: list, reduced: list) -> str:
    """SymPy's C printer over the CSE of the expanded coefficients: the temporaries, then c0..c8."""
    as_products = as_products_of([e for _, e in temporaries] + list(reduced))
    lines = [f"    const double {s} = pose[GT_POSE_{s.name.upper()}];" for s in pose_symbols(expanded)]
    lines += [f"    const double {t} = {sp.ccode(as_products(e))};" for t, e in temporaries]
    lines += [f"    c[{k}] = {sp.ccode(as_products(c))};" for k, c in enumerate(reduced)]
    return ("/* c0..c8 of P(W), expanded into monomials of the pose, then one CSE over the nine: written by\n"
            " * bench/peers.py */\n"
            "static void seed_cse_w_coefficients(const double pose[9], double c[9])\n{\n"
            + "\n".join(lines) + "\n}\n")


def casadi_peer_functions(geometry) -> dict[str, ca.Function]:
    """What a CasADi user would generate, from the independent derivation (gantrytau/derive/casadi_model.py),
    each with CasADi's CSE: the D/E residual and its Jacobian in (beta, q3), the actuators q1, q2,
    q4, q5 given (beta, q3), J5x5, and J5x5 with J5x6."""
    model = casadi_model.casadi_functions(geometry)
    p5, beta, q3 = ca.SX.sym("p5", 5), ca.SX.sym("beta"), ca.SX.sym("q3")
    signs2, signs3 = ca.SX.sym("signs", 2), ca.SX.sym("signs", 3)
    x, y, z, alpha, gamma = ca.vertsplit(p5)
    tcp, rot = ca.vertcat(x, y, z), casadi_model.rotation_from_angles(alpha, beta, gamma)
    phi_de = casadi_model.constraints(geometry, tcp, rot, ca.vertcat(0, 0, q3, 0, 0))[3:5]  # links D, E
    q1 = casadi_model.cart_displacement(geometry, geometry.link("A"), tcp, rot, signs2[0])
    q2 = casadi_model.cart_displacement(geometry, geometry.link("B"), tcp, rot, signs2[1])
    q4 = casadi_model.telescopic_length(geometry, geometry.link("C"), tcp, rot, q2)
    q5 = casadi_model.telescopic_length(geometry, geometry.link("F"), tcp, rot, q3)
    j5x5 = model["jacobian_5x5"](p5, beta, signs3)
    j5x6 = model["jacobian_5x6"](p5, beta, signs3)

    def function(name, inputs, outputs):
        return ca.Function(name, inputs, outputs, {"cse": True})

    return {
        "casadi_de_residual": function("casadi_de_residual", [p5, beta, q3],
                                       [phi_de, ca.jacobian(phi_de, ca.vertcat(beta, q3))]),
        "casadi_actuators": function("casadi_actuators", [p5, beta, q3, signs2], [ca.vertcat(q1, q2, q4, q5)]),
        "casadi_j5x5": function("casadi_j5x5", [p5, beta, signs3], [j5x5]),
        "casadi_j5x5_j5x6": function("casadi_j5x5_j5x6", [p5, beta, signs3], [j5x5, j5x6]),
    }


def casadi_ops(function: ca.Function) -> int:
    """Arithmetic instructions (inputs, outputs and constants aside)."""
    bookkeeping = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}
    return sum(function.instruction_id(k) not in bookkeeping for k in range(function.n_instructions()))


def our_kernel_ops() -> dict[str, int]:
    """Each generated kernel's op count, from the comment above it."""
    text = (GENERATED_C / "gantrytau_kernels.h").read_text()
    found = re.findall(r"(\d+) operations after CSE\. \*/\nstatic (?:inline )?void gt_kernel_(\w+)\(", text)
    return {f"kernel_{name}": int(ops) for ops, name in found}


# ---------------------------------------------------------------- the C harness

def compile_c(arguments: list[str]) -> None:
    """gcc with the flags that decide what the library computes (runtime/c/cflags.txt), not the
    shared library's (-fPIC -shared): the harness is a program."""
    built = subprocess.run(["gcc", *CFLAGS, *arguments], capture_output=True, text=True)
    if built.returncode != 0:
        sys.exit(f"bench/peers.py: the C harness does not build:\n{built.stderr}")


def gsl_flags() -> list[str] | None:
    """GSL's compile and link flags by gsl-config, or None where GSL is not installed."""
    if shutil.which("gsl-config") is None:
        return None
    asked = [subprocess.run(["gsl-config", option], capture_output=True, text=True) for option in ("--cflags", "--libs")]
    if any(a.returncode != 0 for a in asked):
        return None
    return [flag for a in asked for flag in shlex.split(a.stdout)]


def build_harness(expanded: list, cse: tuple[list, list], functions: dict[str, ca.Function],
                  gsl: list[str] | None) -> Path:
    BUILD.mkdir(parents=True, exist_ok=True)
    (BUILD / "seed_coefficients.h").write_text(seed_coefficients_c(expanded))
    (BUILD / "seed_cse_coefficients.h").write_text(seed_cse_coefficients_c(expanded, *cse))
    generator = ca.CodeGenerator("casadi_peers.c", {"with_header": True})
    for function in functions.values():
        generator.add(function)
    generator.generate(str(BUILD) + os.sep)
    binary = BUILD / "harness"
    # CasADi's file as CasADi writes it (its unused parameters warn); ours warning-free
    compile_c(["-c", "-w", str(BUILD / "casadi_peers.c"), "-o", str(BUILD / "casadi_peers.o")])
    names = ["harness.c", "seed.c", "casadi_newton.c", "unlimited.c"] + (["seed_gsl.c"] if gsl is not None else [])
    sources = [BENCH / "peers" / name for name in names]
    compile_c(["-Wall", "-Wextra", "-Werror", "-Wno-unused-function", "-I", str(GENERATED_C),
               "-I", str(BENCH / "peers"), "-I", str(BUILD), "-I", scipy_openblas32.get_include_dir(),
               *(["-DBENCH_HAVE_GSL"] if gsl is not None else []),
               *map(str, sources), *map(str, C_SOURCES), str(BUILD / "casadi_peers.o"),
               "-L", scipy_openblas32.get_lib_dir(), "-l" + scipy_openblas32.get_library(),
               "-Wl,-rpath," + scipy_openblas32.get_lib_dir(), *(gsl or []), "-pthread", "-lm", "-o", str(binary)])
    return binary


def run_harness(binary: Path, poses: np.ndarray, previous: np.ndarray) -> dict:
    poses_file = BUILD / "poses.bin"
    np.ascontiguousarray(np.hstack([poses, previous]), dtype="<f8").tofile(poses_file)
    # one OpenBLAS thread: the thread's CPU clock would not see the work of others
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    ran = subprocess.run([str(binary), str(poses_file)], capture_output=True, text=True, env=environment)
    if ran.returncode != 0:
        sys.exit(f"bench/peers.py: stopped before timing: {ran.stderr.strip()}")
    return json.loads(ran.stdout)


# ---------------------------------------------------------------- the Python entries

@dataclass(frozen=True)
class PythonEntry:
    solve: Callable[[np.ndarray], np.ndarray] | None   # poses (N, 5) -> answers (N, 6): beta, q
    clock: str = "thread"     # "wall" for a call that works on several threads
    skipped: str | None = None
    repeat: int = 1           # the call solves the poses this many times over (one batch of N * repeat)


def numpy_roots_ik(expanded: list) -> Callable[[np.ndarray], np.ndarray]:
    """The seed's way in Python, step for step as bench/peers/seed.c: the expanded coefficients
    (lambdified, no CSE), numpy.roots, the real roots unpolished, q3 by eq. 2.41, the principal
    right-hand branch, q1, q2, q4, q5 by this project's actuator kernel."""
    used = pose_symbols(expanded)
    coefficients = sp.lambdify(used, expanded, modules="math", cse=False)
    slots = [TRIG_POSE.index(s) for s in used]

    def one(pose) -> tuple:
        x, y, z, alpha, gamma = pose
        trig = [x, y, z, math.cos(alpha), math.sin(alpha), math.cos(gamma), math.sin(gamma)]
        roots = np.roots(coefficients(*(trig[k] for k in slots))[::-1])
        arm3 = kernels.arm3_coefficients(trig).coefficients
        candidates = []
        for w in roots[np.abs(roots.imag) <= REAL_ROOT * (1.0 + np.abs(roots.real))].real:
            beta, cb, sb = 2.0 * math.atan(w), (1.0 - w * w) / (1.0 + w * w), 2.0 * w / (1.0 + w * w)
            k = kernels.arm3_equations(arm3, [cb, sb])
            # s' = q3 - X: the peers run the default (ideal) geometry, whose arm3_coefficients take
            # the links at s' = q3 + o3 - TCP.d3 = 0, which is q3 = X there
            s = (k.phi_d - k.phi_e) / (2.0 * (k.x_d - k.x_e))
            if s <= k.x_d and abs(beta) < 0.5 * math.pi:
                candidates.append((abs(beta), beta, cb, sb, s + x))
        if not candidates:
            return (math.nan,) * 6  # the check before timing stops the run
        _, beta, cb, sb, q3 = min(candidates)
        a = kernels.actuators(trig + [cb, sb], (-1.0, -1.0), (q3,))
        return beta, a.q1, a.q2, q3, a.q4, a.q5

    return lambda poses: np.array([one(p) for p in poses.tolist()])


def api_ik(kinematics: Kinematics) -> Callable[[np.ndarray], np.ndarray]:
    def solve(poses):
        solutions = [kinematics.ik(p).solutions[0] for p in poses.tolist()]
        return np.array([(s.beta, *s.q) for s in solutions])
    return solve


def ctypes_gt_ik() -> Callable[[np.ndarray], np.ndarray]:
    """gt_ik through a bare ctypes call with its arguments made once: the floor under the API."""
    import ctypes

    from gantrytau.kinematics.c_backend import STRUCTURES, default

    function = default().library.gt_ik
    pose, solution, link = (ctypes.c_double * 5)(), STRUCTURES["gt_solution"](), ctypes.c_int()

    def solve(poses):
        out = np.empty((len(poses), 6))
        for i, p in enumerate(poses.tolist()):
            pose[:] = p
            function(pose, 0, solution, link)
            out[i, 0], out[i, 1:] = solution.beta, solution.q
        return out
    return solve


def repeated(poses: np.ndarray, repeat: int, cache: dict) -> np.ndarray:
    """The poses `repeat` times over, made once (not timed with the call)."""
    if cache.get("of") is not poses:
        cache.update(of=poses, rows=np.ascontiguousarray(np.tile(poses, (repeat, 1))))
    return cache["rows"]


def api_ik_batch(threads: int, repeat: int = 1, clock: str | None = None) -> PythonEntry:
    kinematics, cache = Kinematics("c"), {}

    def solve(poses):
        batch = kinematics.ik_batch(repeated(poses, repeat, cache), mode="000", threads=threads)
        return np.column_stack([batch.beta, batch.q])[:len(poses)]
    return PythonEntry(solve, clock=clock or ("thread" if threads == 1 else "wall"), repeat=repeat)


def ctypes_gt_ik_batch() -> PythonEntry:
    """gt_ik_batch on one thread by a bare ctypes call, its arrays made once: gt_ik in a C loop,
    timed in this process beside the numpy API (the C harness runs in another process, at
    another moment of a shared machine)."""
    from gantrytau.kinematics.c_backend import SOLUTION_DTYPE, STATUS_DTYPE, _int_pointer, _rows_pointer, _solutions_pointer
    from gantrytau.kinematics.c_backend import default

    function, made = default().library.gt_ik_batch, {}

    def solve(poses):
        if made.get("of") is not poses:
            n = len(poses)
            solutions, status, link = np.zeros(n, SOLUTION_DTYPE), np.zeros(n, STATUS_DTYPE), np.zeros(n, STATUS_DTYPE)
            made.update(of=poses, solutions=solutions, arguments=(
                _rows_pointer(poses, 5), n, 0, 1, _solutions_pointer(solutions), _int_pointer(status),
                _int_pointer(link)))
        function(*made["arguments"])
        return np.column_stack([made["solutions"]["beta"], made["solutions"]["q"]])
    return PythonEntry(solve)


def python_entries(expanded: list) -> dict[str, PythonEntry]:
    return {
        "numpy_roots": PythonEntry(numpy_roots_ik(expanded)),
        "ctypes_gt_ik": PythonEntry(ctypes_gt_ik()),
        "api_c_ik": PythonEntry(api_ik(Kinematics("c"))),
        "api_python_ik": PythonEntry(api_ik(Kinematics("python"))),
        "ctypes_gt_ik_batch": ctypes_gt_ik_batch(),
        "api_c_ik_batch_1": api_ik_batch(1),
        "api_c_ik_batch_2": api_ik_batch(2),
        "api_c_ik_batch_1_50k": api_ik_batch(1, BIG_BATCH, clock="wall"),
        "api_c_ik_batch_2_50k": api_ik_batch(2, BIG_BATCH),
    }


CLOCKS = {"thread": time.thread_time_ns, "wall": time.perf_counter_ns}


def figures(samples: list[float], clock: str) -> dict:
    """An entry's ns per pose in each repeat (in order), their median and the best."""
    return {"median_ns": statistics.median(samples), "best_ns": min(samples), "clock": clock, "samples_ns": samples}


def paired_median(ours: list[float], theirs: list[float]) -> float:
    """The median over repeats of ours / theirs within each repeat: a slow spell of the machine
    falls on both alike, so this is steadier than the ratio of the medians."""
    return statistics.median(a / b for a, b in zip(ours, theirs))


def tolerance() -> str:
    return f"{TOLERANCE:g}".replace("e-0", "e-")


def time_python(entries: dict[str, PythonEntry], poses: np.ndarray, answers: np.ndarray) -> tuple[dict, dict]:
    """Check each entry's answers against ours (their largest deviation), then time them as the
    C harness does."""
    runnable = {name: entry for name, entry in entries.items() if entry.skipped is None}
    deviations = {}
    for name, entry in runnable.items():
        deviations[name] = float(np.max(np.abs(entry.solve(poses) - answers)))
        if not deviations[name] <= TOLERANCE:
            sys.exit(f"bench/peers.py: stopped before timing: {name} differs from ours by {deviations[name]:.3g} "
                     f"(more than {tolerance()})")
    samples = {name: [] for name in runnable}
    for _ in range(REPEATS):
        for name, entry in runnable.items():
            clock = CLOCKS[entry.clock]
            start = clock()
            entry.solve(poses)
            samples[name].append((clock() - start) / (len(poses) * entry.repeat))
    measured = {name: figures(s, runnable[name].clock) for name, s in samples.items()}
    for name, entry in entries.items():
        if entry.skipped is not None:
            print(f"{name}: skipped ({entry.skipped})")
            measured[name] = {"skipped": entry.skipped}
    return measured, deviations


# ---------------------------------------------------------------- the comparisons

LABELS = {
    "gt_ik": "`gt_ik` (principal)",
    "gt_ik_all": "`gt_ik_all` (every solution)",
    "gt_ik_track": "`gt_ik_track` (beta of the pose 1 ms before)",
    "gt_jacobians_5x5": "`gt_jacobians` J5x5 (j5x6 NULL)",
    "gt_jacobians_5x5_5x6": "`gt_jacobians` J5x5 + J5x6",
    "gt_fk_warm": "`gt_fk` (from the pose 1 ms before)",
    "gt_ik_unlimited": "`gt_ik` without limits (-DGT_HAS_LIMITS=0)",
    "gt_ik_all_unlimited": "`gt_ik_all` without limits",
    "gt_ik_track_unlimited": "`gt_ik_track` without limits",
    "gt_limit_margins": "`gt_limit_margins` (all 38 margins)",
    "seed_ik": "seed's way in C: expanded coefficients + LAPACK dhseqr",
    "seed_ik_all": "seed's way in C, every solution",
    "seed_gsl_ik": "seed's way, strongest: expand + CSE coefficients + GSL `gsl_poly_complex_solve`",
    "seed_gsl_ik_all": "seed's way, strongest, every solution",
    "seed_roots": "LAPACK `dhseqr` on the companion matrix",
    "seed_gsl_roots": "GSL `gsl_poly_complex_solve`",
    "gt_beta_roots": "`gt_beta_roots` (from the pose: coefficients, real roots polished, q3 of each)",
    "casadi_track": "CasADi's C: Newton on the D/E residual + Jacobian",
    "casadi_j5x5": "CasADi's C: J5x5",
    "casadi_j5x5_j5x6": "CasADi's C: J5x5 + J5x6",
    "numpy_roots": "seed's way in Python: `numpy.roots`",
    "api_c_ik": "`Kinematics(\"c\").ik`",
    "ctypes_gt_ik": "`gt_ik` by a bare ctypes call (arguments made once)",
    "api_python_ik": "`Kinematics(\"python\").ik`",
    "api_c_ik_batch_1": "`Kinematics(\"c\").ik_batch`, threads=1",
    "api_c_ik_batch_2": "`Kinematics(\"c\").ik_batch`, threads=2 (wall clock)",
    "ctypes_gt_ik_batch": "`gt_ik` in a C loop (`gt_ik_batch`, threads=1, bare ctypes call, arrays made once)",
    "api_c_ik_batch_1_50k": "`Kinematics(\"c\").ik_batch` of 50,000 poses, threads=1 (wall clock)",
    "api_c_ik_batch_2_50k": "`Kinematics(\"c\").ik_batch` of 50,000 poses, threads=2 (wall clock)",
    "seed_coefficients": "seed's coefficients (expanded, SymPy's C printer, no CSE)",
    "seed_cse_coefficients": "seed's coefficients, strongest (expanded, then one SymPy CSE over the nine)",
    "casadi_de_residual": "CasADi's D/E residual + 2x2 Jacobian (one Newton step)",
    "casadi_actuators": "CasADi's q1, q2, q4, q5",
}


def label(name: str) -> str:
    return LABELS.get(name) or f"`gt_{name}`"  # our kernels: kernel_x is gt_kernel_x


@dataclass(frozen=True)
class Row:
    """ours beside peer, and issue 10's target for the pair: `speedup` (peer / ours at least
    this), `at_most` (ours / peer at most this) or `overhead_ns` (ours - peer at most this)."""
    ours: str
    peer: str
    goal: str | None = None
    value: float = 0.0

    def describe(self) -> str:
        return {"speedup": f"peer/ours >= {self.value:g}", "at_most": f"ours/peer <= {self.value:g}",
                "overhead_ns": f"ours - peer <= {self.value:g} ns", None: "-"}[self.goal]

    def measure(self, ratio: float, difference: float) -> str:
        """The figure the target is about, as the table shows it."""
        if self.goal == "overhead_ns":
            return f"{difference:,.0f} ns"
        return f"{ratio:.2f}" if self.goal == "at_most" else f"{1.0 / ratio:.2f}"

    def met(self, ratio: float, difference: float) -> bool | None:
        if self.goal is None:
            return None
        return {"speedup": 1.0 / ratio >= self.value, "at_most": ratio <= self.value,
                "overhead_ns": difference <= self.value}[self.goal]


ROWS = (
    # issue 10's targets of the full IK, against the strongest form of the seed's way (issue 26);
    # the seed's own form beside it, and how much faster the strongest form is than it
    Row("gt_ik", "seed_gsl_ik", "speedup", 15),
    Row("gt_ik_all", "seed_gsl_ik_all", "speedup", 6),
    Row("gt_ik", "seed_ik"),
    Row("gt_ik_all", "seed_ik_all"),
    Row("seed_gsl_ik", "seed_ik"),
    Row("gt_ik_track", "casadi_track", "speedup", 2),
    Row("gt_jacobians_5x5", "casadi_j5x5", "speedup", 2),
    Row("gt_jacobians_5x5_5x6", "casadi_j5x5_j5x6"),
    Row("gt_fk_warm", "gt_ik_track", "at_most", 3),
    # what the limit checks cost (the difference), and the kinematics alone beside the peers
    Row("gt_ik", "gt_ik_unlimited"),
    Row("gt_ik_all", "gt_ik_all_unlimited"),
    Row("gt_ik_track", "gt_ik_track_unlimited"),
    Row("gt_ik_unlimited", "seed_gsl_ik"),
    Row("gt_ik_all_unlimited", "seed_gsl_ik_all"),
    Row("gt_ik_track_unlimited", "casadi_track"),
    Row("gt_fk_warm", "gt_ik_track_unlimited"),
    Row("api_c_ik", "ctypes_gt_ik", "overhead_ns", 2000),
    Row("api_c_ik", "numpy_roots"),
    Row("api_python_ik", "numpy_roots"),
    Row("api_c_ik_batch_1", "ctypes_gt_ik_batch", "at_most", 1.3),
    Row("api_c_ik_batch_1", "gt_ik"),
    Row("api_c_ik_batch_2", "api_c_ik_batch_1", "speedup", 1.7),
    Row("api_c_ik_batch_2_50k", "api_c_ik_batch_1_50k", "speedup", 1.7),
)


def compare(entries: dict) -> list[dict]:
    rows = []
    for row in ROWS:
        ours, peer = entries[row.ours], entries[row.peer]
        common = {"ours": row.ours, "peer": row.peer, "target": row.describe()}
        if "skipped" in ours or "skipped" in peer:
            rows.append({**common, "ours_ns": ours.get("median_ns", "skipped"),
                         "peer_ns": peer.get("median_ns", "skipped"), "ratio": "skipped", "met": "skipped"})
            continue
        ratio = paired_median(ours["samples_ns"], peer["samples_ns"])
        difference = statistics.median(a - b for a, b in zip(ours["samples_ns"], peer["samples_ns"]))
        rows.append({**common, "ours_ns": ours["median_ns"], "peer_ns": peer["median_ns"], "ratio": ratio,
                     "difference_ns": difference, "measured": row.measure(ratio, difference),
                     "met": row.met(ratio, difference)})
    return rows


# The targets table: each target's pair, and the pair of the kinematics alone (the library built
# without the machine's limits, -DGT_HAS_LIMITS=0) held to the same target, where there is one
TARGETS = (
    ("full IK 15x the seed's way (its strongest form)", ("gt_ik", "seed_gsl_ik"), ("gt_ik_unlimited", "seed_gsl_ik")),
    ("all solutions 6x the seed's way (its strongest form)", ("gt_ik_all", "seed_gsl_ik_all"),
     ("gt_ik_all_unlimited", "seed_gsl_ik_all")),
    ("tracking IK 2x CasADi's C", ("gt_ik_track", "casadi_track"), ("gt_ik_track_unlimited", "casadi_track")),
    ("J5x5 2x CasADi's C", ("gt_jacobians_5x5", "casadi_j5x5"), None),
    ("warm FK at most 3 tracking IKs", ("gt_fk_warm", "gt_ik_track"), ("gt_fk_warm", "gt_ik_track_unlimited")),
    ("`Kinematics(\"c\").ik` at most 2,000 ns over a bare ctypes call", ("api_c_ik", "ctypes_gt_ik"), None),
    ("numpy batch at most 1.3x the C loop", ("api_c_ik_batch_1", "ctypes_gt_ik_batch"), None),
    ("2 threads 1.7x 1 (1000 poses)", ("api_c_ik_batch_2", "api_c_ik_batch_1"), None),
    ("2 threads 1.7x 1 (50,000 poses)", ("api_c_ik_batch_2_50k", "api_c_ik_batch_1_50k"), None),
)


def target_table(rows: list[dict]) -> list[dict]:
    """Each target as measured with the limit checks, and for the kinematics alone."""
    found = {(r["ours"], r["peer"]): r for r in rows}
    goals = {(r.ours, r.peer): r for r in ROWS}
    table = []
    for description, pair, alone in TARGETS:
        row, goal = found[pair], goals[pair]
        entry = {"target": description, "measured": row.get("measured", row["ratio"]), "met": row["met"]}
        if alone is not None:
            other = found[alone]
            if other["ratio"] == "skipped":
                entry.update(alone_measured="skipped", alone_met="skipped")
            else:
                held = Row(*alone, goal.goal, goal.value)
                entry.update(alone_measured=held.measure(other["ratio"], other["difference_ns"]),
                             alone_met=held.met(other["ratio"], other["difference_ns"]))
        table.append(entry)
    return table


def kernel_table(entries: dict, ops: dict[str, int]) -> tuple[float, list[dict]]:
    """Each kernel's ops per ns beside the multiply-add loop's (the machine's pace)."""
    loop = entries["multiply_add_loop"]
    table = []
    for name, count in ops.items():
        if "skipped" in entries.get(name, {}):
            continue
        if name not in entries:
            print(f"{name}: not timed (bench/peers/harness.c has no entry for it)")
            continue
        ns = entries[name]["median_ns"]
        table.append({"kernel": name, "ops": count, "median_ns": ns, "ops_per_ns": count / ns,
                      "of_multiply_add": count * paired_median(loop["samples_ns"], entries[name]["samples_ns"])})
    return 1.0 / loop["median_ns"], table


# ---------------------------------------------------------------- the report

GSL_ENTRIES = ("seed_gsl_ik", "seed_gsl_ik_all", "seed_gsl_roots", "seed_cse_coefficients")

# The IK's steps apart (the second table): what each way spends on the coefficients and on the roots
STEPS = (
    ("the nine coefficients of P(W)", ("kernel_w_poly_coefficients", "seed_coefficients", "seed_cse_coefficients")),
    ("P(W)'s real roots, from the coefficients", ("seed_roots", "seed_gsl_roots")),
    ("the real roots polished with q3 of each, from the pose", ("gt_beta_roots",)),
    ("the whole principal IK", ("gt_ik", "seed_ik", "seed_gsl_ik")),
)


def gsl_version() -> str:
    if shutil.which("gsl-config") is None:
        return "not installed"
    return subprocess.run(["gsl-config", "--version"], capture_output=True, text=True).stdout.strip()


def machine() -> dict:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor())
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    return {"cpu": cpu, "cores": os.cpu_count(), "gcc": gcc, "python": platform.python_version(), "gsl": gsl_version(),
            **{package: version(package) for package in ("numpy", "sympy", "casadi", "scipy-openblas32")}}


def ns(value) -> str:
    return value if isinstance(value, str) else f"{value:,.0f}" if value >= 100 else f"{value:.1f}"


def markdown(results: dict) -> str:
    m, ops = results["machine"], results["coefficient_ops"]
    lines = [
        f"Measured by `bench/peers.py` on {m['cpu']} ({m['cores']} cores), {m['gcc']}, GSL {m['gsl']}, "
        f"{results['date']}; the whole run took {results['run_time_s']:.0f} s. Medians of {results['repeats']} "
        f"interleaved repeats over the same {results['poses']} reachable poses (mode 000), ns per pose: C timed in C "
        f"on the thread's CPU clock, Python in Python. Tracking and FK start from the pose 1 ms before (50 mm/s "
        f"along a line). Every peer first gave our answers to {tolerance()}. Ratios and differences are taken within "
        f"each repeat, then their median; the targets are issue 10's (speed-up: peer / ours), those of the full IK "
        f"stated against the strongest form of the seed's way (issue 26)."]
    if results.get("gsl_skipped"):
        lines += ["", f"**The seed's way with GSL: skipped.** {results['gsl_skipped']}."]
    yes = {True: "yes", False: "no", None: "-"}
    lines += ["", "The targets (issue 10's), as measured in this run: with the machine's limit checks, as every IK "
              "runs, and for the kinematics alone (the same library built with `-DGT_HAS_LIMITS=0`, held to the "
              "same target against the same peer). A speed-up is the peer's time over ours; FK's figure is its "
              "time over a tracking IK's; the API's is the difference in ns.",
              "", "| target | with the limit checks | met? | the kinematics alone | met? |", "|---|---:|---|---:|---|"]
    for t in results["targets"]:
        lines.append(f"| {t['target']} | {t['measured']} | {yes.get(t['met'], t['met'])} | "
                     f"{t.get('alone_measured', '-')} | {yes.get(t.get('alone_met'), t.get('alone_met'))} |")
    lines += ["", "Every pair measured, ns per pose (medians) and the measured figure:"]
    lines += ["", "| call | ours ns | peer | peer ns | measured | target | met? |", "|---|---:|---|---:|---:|---|---|"]
    for row in results["rows"]:
        met = {True: "yes", False: "no", None: "-"}.get(row["met"], row["met"])
        lines.append(f"| {label(row['ours'])} | {ns(row['ours_ns'])} | {label(row['peer'])} | {ns(row['peer_ns'])} | "
                     f"{row.get('measured', row['ratio'])} | {row['target']} | {met} |")
    deviations = ", ".join(f"`{name}` {off:.0e}" if off else f"`{name}` 0"
                           for name, off in results["deviations"].items())
    lines += [
        "", f"Before any timing, at each of the {results['poses']} poses, the seed's ways gave `gt_ik`'s principal "
        f"solution and all of `gt_ik_all`'s, {results['solutions_compared']:,} in all (the same count, modes and "
        f"order), within {tolerance()} in beta and q. Largest deviation from our answers (beta, q; Jacobian entries "
        f"relative): {deviations}.",
        "", f"The seed's way's coefficient code, in this project's count (x**n is n - 1 products, as the C has it): "
        f"expanded into {ops['monomials']:,} monomials and printed without CSE, {ops['seed_coefficients']:,} ops; the "
        f"same expansion after one SymPy CSE over the nine coefficients, {ops['seed_cse_coefficients']:,} ops "
        f"(SymPy's own `count_ops`, x**n one op: {ops['seed_cse_coefficients_sympy_count']:,}); this project's "
        f"kernel, the structured derivation after CSE, {ops['kernel_w_poly_coefficients']:,} ops.",
        "", "The principal IK's steps apart (the same run):", "",
        "| step | code | ns |", "|---|---|---:|"]
    for step, names in STEPS:
        for name in names:
            entry = results["entries"].get(name, {"skipped": True})
            lines.append(f"| {step} | {label(name)} | {'skipped' if 'skipped' in entry else ns(entry['median_ns'])} |")
    lines += [
        "", f"Each kernel alone, on the solution's pose, beside a multiply-add loop compiled alike (gcc -O2, scalar, "
        f"10 independent chains): {results['multiply_add_ops_per_ns']:.2f} ops per ns. Ops are counted in the "
        f"source; gcc folds some (and the seed's repeated products), so a kernel can outpace the loop.",
        "", "| kernel | ops | ns | ops per ns | of the loop's |", "|---|---:|---:|---:|---:|"]
    for k in results["kernels"]:
        lines.append(f"| {label(k['kernel'])} | {k['ops']:,} | {ns(k['median_ns'])} | {k['ops_per_ns']:.2f} | "
                     f"{k['of_multiply_add']:.0%} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    started = time.perf_counter()
    gsl = gsl_flags()
    if gsl is None:
        print(f"bench/peers.py: {GSL_MISSING}", file=sys.stderr)
    geometry = load_geometry()
    poses, previous, answers = reachable_poses(Kinematics("c"))
    expanded = seed_coefficients(geometry)
    cse = seed_cse(expanded)
    functions = casadi_peer_functions(geometry)
    ops = {**our_kernel_ops(), "seed_coefficients": sum(count_ops(c) for c in expanded),
           "seed_cse_coefficients": cse_ops(*cse), **{name: casadi_ops(f) for name, f in functions.items()}}
    harness = run_harness(build_harness(expanded, cse, functions, gsl), poses, previous)
    entries = {name: figures(samples, "thread") for name, samples in harness["entries"].items()}
    if gsl is None:
        entries.update({name: {"skipped": GSL_MISSING} for name in GSL_ENTRIES})
    python_figures, python_deviations = time_python(python_entries(expanded), poses, answers)
    entries.update(python_figures)
    entries = {name: {"label": label(name), **e} for name, e in entries.items()}
    pace, kernels_measured = kernel_table(entries, ops)
    rows = compare(entries)
    results = {
        "machine": machine(),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "poses": harness["poses"], "repeats": harness["repeats"], "tolerance": harness["tolerance"],
        "solutions_compared": harness["solutions_compared"], "gsl_skipped": GSL_MISSING if gsl is None else None,
        "deviations": {**harness["deviations"], **python_deviations},
        "coefficient_ops": {
            "kernel_w_poly_coefficients": ops["kernel_w_poly_coefficients"],
            "seed_coefficients": ops["seed_coefficients"], "seed_cse_coefficients": ops["seed_cse_coefficients"],
            "seed_cse_coefficients_sympy_count": sympy_count_ops(*cse),
            "monomials": sum(len(sp.Add.make_args(c)) for c in expanded)},
        "rows": rows, "targets": target_table(rows), "kernels": kernels_measured, "multiply_add_ops_per_ns": pace,
        "entries": entries, "run_time_s": time.perf_counter() - started,
    }
    # issue 28 item 8: the inverse dynamics beside CasADi's C, on the same poses (bench/dynamics_bench.py)
    import dynamics_bench

    results["dynamics"] = dynamics_bench.run(poses)
    results["run_time_s"] = time.perf_counter() - started
    (BENCH / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    table = markdown(results) + "\n" + dynamics_bench.markdown(results["dynamics"])
    (BENCH / "results.md").write_text(table)
    print(table)
    if gsl is None:
        print(f"bench/peers.py: {GSL_MISSING}", file=sys.stderr)
    if results["run_time_s"] > TIME_LIMIT:
        sys.exit(f"bench/peers.py: the run took {results['run_time_s']:.0f} s, more than {TIME_LIMIT:.0f} s")


if __name__ == "__main__":
    main()
