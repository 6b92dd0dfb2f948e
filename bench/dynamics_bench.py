"""make bench, issue 28 item 8: the inverse dynamics in C beside CasADi's generated C of an
independent derivation (bench/dynamics_reference.py), in one process (bench/peers/dynamics_harness.c),
on the bench's reachable poses (bench/peers.py) with a rate and an acceleration each, mode 000.
bench/peers.py runs it after its own rows and writes its figures into bench/results.json
("dynamics") and bench/results.md; `python bench/dynamics_bench.py` runs it alone (prints them).

What is timed, per motion (the thread's CPU clock, medians of 21 interleaved repeats):
  gt_inverse_dynamics            the principal IK with the machine's limit checks, then as _at;
  the same without limits        the library built with GT_HAS_LIMITS 0 (bench/peers/unlimited.c);
  gt_inverse_dynamics_at         at gt_ik's solution: gt_jacobians' verdict (its kernel), the
                                 constraints' derivatives, the 6x6 and 5x5 LU solves, the
                                 curvature and tree_forces kernels;
  CasADi's C at the same solution  CasADi's generated dPhi/dz, curvature and tau_z (Lagrange by AD,
                                 with CasADi's CSE, masses, tube lengths and gravity as inputs as
                                 ours) around generic dense LU (the library's linear algebra
                                 before the sparse Phi_dep and Lagrange multipliers);
and the generated kernels alone beside CasADi's functions alone.
"""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
import dynamics_reference  # noqa: E402  (bench/ is not a package)

BUILD = BENCH.parent / "build" / "peers"
RATE, ACCEL = 0.5, 3.0   # m/s, rad/s; m/s^2, rad/s^2: each component uniform in +-this
AIM_NS, AIM_SPEEDUP = 1000.0, 2.0
PINOCCHIO = ("not timed: Pinocchio models kinematic trees (its closed loops only as constraint models for "
             "its constrained forward dynamics and proximal solvers, not an inverse dynamics with loops "
             "closed); this machine's six links close five loops through the platform, its actuators are "
             "prismatic carts and two telescopic links, and its passive joints are universal and "
             "spherical joints whose motions follow from the constraints. Its RNEA/regressor of a serial "
             "sub-chain would be one link's tree without the loop closure, not this machine's force")

LABELS = {
    "gt_inverse_dynamics": "`gt_inverse_dynamics` (principal IK with the limit checks, then the dynamics)",
    "gt_inverse_dynamics_unlimited": "`gt_inverse_dynamics` without limits (-DGT_HAS_LIMITS=0)",
    "gt_inverse_dynamics_at": "`gt_inverse_dynamics_at` (at the IK's solution)",
    "casadi_inverse_dynamics_at": "CasADi's C at the IK's solution: dPhi/dz, curvature, tau_z by Lagrange + dense LU",
    "gt_ik_dynamics_poses": "`gt_ik` (principal) on the same poses",
    "kernel_tree_forces": "`gt_kernel_tree_forces` (Q_z)",
    "casadi_tau": "CasADi's tau_z (Lagrange's equations by AD)",
    "kernel_constraint_curvature": "`gt_kernel_constraint_curvature` (gamma)",
    "casadi_curvature": "CasADi's curvature (d2Phi/dz2 z' z')",
}
ROWS = (
    ("gt_inverse_dynamics_at", "casadi_inverse_dynamics_at", "speedup", AIM_SPEEDUP),
    ("gt_inverse_dynamics_unlimited", "casadi_inverse_dynamics_at", None, None),
    ("gt_inverse_dynamics", "casadi_inverse_dynamics_at", None, None),
    ("gt_inverse_dynamics", "gt_inverse_dynamics_unlimited", None, None),
    ("gt_inverse_dynamics", "gt_inverse_dynamics_at", None, None),
    ("kernel_tree_forces", "casadi_tau", None, None),
    ("kernel_constraint_curvature", "casadi_curvature", None, None),
)


def motions(poses: np.ndarray, seed: int = 28) -> np.ndarray:
    """(N, 15): each pose with rates and accelerations."""
    rng = np.random.default_rng(seed)
    n = len(poses)
    return np.hstack([poses, rng.uniform(-RATE, RATE, (n, 5)), rng.uniform(-ACCEL, ACCEL, (n, 5))])


def kernel_ops() -> dict[str, int]:
    import re

    from gantrytau.kinematics.c_backend import GENERATED_C

    text = (GENERATED_C / "gantrytau_dynamics_kernels.h").read_text()
    found = re.findall(r"(\d+) operations after CSE\. \*/\nstatic (?:inline )?void gt_kernel_(\w+)\(", text)
    return {f"kernel_{name}": int(ops) for ops, name in found}


def build(functions: dict[str, ca.Function]) -> Path:
    from gantrytau.core.compiler import CFLAGS
    from gantrytau.kinematics.c_backend import C_SOURCES, GENERATED_C

    BUILD.mkdir(parents=True, exist_ok=True)
    generator = ca.CodeGenerator("casadi_dynamics.c", {"with_header": True})
    for function in functions.values():
        generator.add(function)
    generator.generate(str(BUILD) + os.sep)

    def gcc(arguments):
        built = subprocess.run(["gcc", *CFLAGS, *arguments], capture_output=True, text=True)
        if built.returncode != 0:
            sys.exit(f"bench/dynamics_bench.py: the C harness does not build:\n{built.stderr}")

    # CasADi's file as CasADi writes it (its unused parameters warn); ours warning-free
    gcc(["-c", "-w", str(BUILD / "casadi_dynamics.c"), "-o", str(BUILD / "casadi_dynamics.o")])
    binary = BUILD / "dynamics_harness"
    gcc(["-Wall", "-Wextra", "-Werror", "-Wno-unused-function", "-I", str(GENERATED_C), "-I", str(BENCH / "peers"),
         "-I", str(BUILD), str(BENCH / "peers" / "dynamics_harness.c"), str(BENCH / "peers" / "unlimited.c"),
         *map(str, C_SOURCES), str(BUILD / "casadi_dynamics.o"), "-pthread", "-lm", "-o", str(binary)])
    return binary


def run(poses: np.ndarray) -> dict:
    """Build, check and time; the figures as bench/results.json keeps them."""
    from gantrytau.machine.machine import default_machine

    functions = dynamics_reference.lagrange_functions(dynamics_reference.Geometry(default_machine().geometry))
    binary = build(functions)
    rows = motions(poses)
    path = BUILD / "dynamics_motions.bin"
    np.ascontiguousarray(rows, dtype="<f8").tofile(path)
    ran = subprocess.run([str(binary), str(path)], capture_output=True, text=True)
    if ran.returncode != 0:
        sys.exit(f"bench/dynamics_bench.py: stopped before timing: {ran.stderr.strip()}")
    harness = json.loads(ran.stdout)
    entries = {name: {"label": LABELS[name], "median_ns": statistics.median(s), "best_ns": min(s), "samples_ns": s}
               for name, s in harness["entries"].items()}
    compared = []
    for ours, peer, goal, value in ROWS:
        a, b = entries[ours]["samples_ns"], entries[peer]["samples_ns"]
        speedup = statistics.median(y / x for x, y in zip(a, b))   # peer / ours within each repeat
        row = {"ours": ours, "peer": peer, "ours_ns": entries[ours]["median_ns"], "peer_ns": entries[peer]["median_ns"],
               "speedup": speedup, "target": f"peer/ours >= {value:g}" if goal else "-"}
        if goal:
            row["met"] = speedup >= value
        compared.append(row)
    ops = {**kernel_ops(), **{name: dynamics_reference.operations(f) for name, f in functions.items()}}
    unlimited = entries["gt_inverse_dynamics_unlimited"]["median_ns"]
    at = entries["gt_inverse_dynamics_at"]["median_ns"]
    targets = [
        {"target": "at most 1 us per call in C without limits (with the IK)", "measured": f"{unlimited:,.0f} ns",
         "met": unlimited <= AIM_NS},
        {"target": "at most 1 us per call in C at an IK solution (no IK)", "measured": f"{at:,.0f} ns",
         "met": at <= AIM_NS},
        {"target": "at least 2x CasADi's C (both at the IK's solution)",
         "measured": f"{compared[0]['speedup']:.2f}", "met": compared[0]["met"]},
    ]
    return {"motions": harness["motions"], "repeats": harness["repeats"], "tolerance": harness["tolerance"],
            "casadi_deviation": harness["casadi_deviation"], "rate": RATE, "accel": ACCEL, "entries": entries,
            "rows": compared, "targets": targets, "ops": ops, "pinocchio": PINOCCHIO}


def _ns(value: float) -> str:
    return f"{value:,.0f}" if value >= 100 else f"{value:.1f}"


def markdown(results: dict) -> str:
    yes = {True: "yes", False: "no"}
    ops = results["ops"]
    lines = [
        "## Inverse dynamics (issue 28)", "",
        f"The same run, {results['motions']} motions: the bench's reachable poses (mode 000), each with rates "
        f"uniform in +-{results['rate']:g} (m/s, rad/s) and accelerations in +-{results['accel']:g} (m/s^2, rad/s^2), "
        f"the issue's assumed masses, tube lengths and gravity passed as arguments to both sides. C timed in C "
        f"(bench/peers/dynamics_harness.c, the thread's CPU clock), medians of {results['repeats']} interleaved "
        f"repeats, ns per motion; speed-ups taken within each repeat, then their median. The peer: CasADi's "
        f"generated C (with its CSE) of an independent derivation, Lagrange's equations of the bodies' energies by "
        f"AD (bench/dynamics_reference.py), at the same IK solution, around dense LU with partial pivoting (the 6x6 of "
        f"Phi_dep for S and z'', the 5x5 of J5x5^T: the library's own linear algebra until it took Phi_dep's sparsity "
        f"and Lagrange's multipliers, one dense 6x6 solve of dPhi/dpose^T; so the speed-up at the IK's solution is "
        f"the generated code and that algebra, the kernel rows below the generated code alone). Before "
        f"timing, its forces agreed with `gt_inverse_dynamics_at`'s at every motion to {results['casadi_deviation']:.1e} "
        f"(relative to the largest force; the check's bound {results['tolerance']:g}).",
        "", "| target | measured | met? |", "|---|---:|---|"]
    for t in results["targets"]:
        lines.append(f"| {t['target']} | {t['measured']} | {yes[t['met']]} |")
    lines += ["", "| call | ours ns | peer | peer ns | peer/ours | target |", "|---|---:|---|---:|---:|---|"]
    for row in results["rows"]:
        e = results["entries"]
        lines.append(f"| {e[row['ours']]['label']} | {_ns(row['ours_ns'])} | {e[row['peer']]['label']} | "
                     f"{_ns(row['peer_ns'])} | {row['speedup']:.2f} | {row['target']} |")
    lines += [
        "", f"`gt_ik` alone on the same poses: {_ns(results['entries']['gt_ik_dynamics_poses']['median_ns'])} ns. "
        f"Op counts: ours (the generated kernels after CSE) constraint_curvature {ops['kernel_constraint_curvature']:,}, "
        f"tree_forces {ops['kernel_tree_forces']:,} (with the kinematics' constraints 435, constraints_dq 41 and "
        f"jacobians 413 for the verdict); CasADi's (instructions) dPhi/dz {ops['casadi_phi_z']:,}, curvature "
        f"{ops['casadi_curvature']:,}, tau_z {ops['casadi_tau']:,}.",
        "", f"Pinocchio (pip `pin`): {results['pinocchio']}."]
    return "\n".join(lines) + "\n"


def main() -> None:
    sys.path.insert(0, str(BENCH))
    from peers import reachable_poses

    from gantrytau.kinematics.api import Kinematics

    poses, _, _ = reachable_poses(Kinematics("c"))
    print(markdown(run(poses)))


if __name__ == "__main__":
    main()
