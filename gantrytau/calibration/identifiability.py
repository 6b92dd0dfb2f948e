"""Which parameters a set of measurements determines (docs/guides/calibration.md#identifiability).

The stacked identification Jacobian (3 rows per measured pose, a column per parameter) has a
null space however many poses are measured: a rigid motion of the whole base (tracks and base
joints) is absorbed by the tracker's frame (6); each cart's encoder offset trades against a
shift of its base joints along its track (3); and a rotation of every platform offset together
only turns the platform's frame, which the tracker, measuring the TCP alone, cannot see (3).
Poorly chosen poses add more.

Columns are taken in a fixed order of preference (the tracker's frame first, the machine
frame's defining values last) and a column is kept when, scaled to unit length, more than
RANK_TOLERANCE of it is left after projecting out the columns kept before it. The rest are fixed
at nominal: the calibrated machine keeps the nominal machine frame (track 3's direction, link
E's base joint, ...) and the tracker frame carries the rigid transform.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.calibration.parameters import MACHINE, NAMES, TRACKER

RANK_TOLERANCE = 1e-6
# the null space's size for any set of poses: 6 (the base's rigid motion) + 3 (encoder offsets
# against base joints) + 3 (the platform frame's rotation)
STRUCTURALLY_FIXED = 12


def _preference() -> tuple[int, ...]:
    """Parameter indices, the most wanted estimated first."""
    def block(prefix_links, group, axes="xyz"):
        return [NAMES.index(f"{link}.{group}.{axis}") for link in prefix_links for axis in axes]
    order = [NAMES.index(name) for name in TRACKER]
    order += [NAMES.index(f"q{j}.encoder_offset") for j in range(1, 6)]
    order += [NAMES.index(f"{link}.length") for link in "ABDE"]
    order += [NAMES.index(f"track{cart}.tilt_{axis}") for cart in (1, 2) for axis in ("e2", "e3")]
    order += block("FEDCB", "platform_offset") + block("A", "platform_offset", "zyx")
    order += block("CFDB", "base_offset", "zyx") + block("A", "base_offset", "zyx") + block("E", "base_offset", "zyx")
    order += [NAMES.index(f"track3.tilt_{axis}") for axis in ("e2", "e3")]
    assert sorted(order) == list(range(len(NAMES)))  # noqa: S101 (a constant, checked once)
    return tuple(order)


PREFERENCE = _preference()


@dataclass(frozen=True)
class Identifiability:
    free: tuple[int, ...]                 # indices into NAMES, in NAMES order
    fixed: tuple[int, ...]                # fixed at nominal
    singular_values: tuple[float, ...]    # of the column-scaled Jacobian, largest first
    # for each fixed parameter, what the kept ones do in its place: changing it by 1 moves every
    # measurement as these changes of kept parameters do ({name: coefficient}, largest first)
    equivalents: tuple[tuple[str, dict], ...]

    @property
    def fixed_names(self) -> list[str]:
        return [NAMES[i] for i in self.fixed]

    @property
    def free_machine(self) -> tuple[int, ...]:
        return tuple(i for i in self.free if i < len(MACHINE))


def _equivalent(jacobian, kept, index) -> dict:
    coefficients, *_ = np.linalg.lstsq(jacobian[:, kept], jacobian[:, index], rcond=None)
    order = np.argsort(-np.abs(coefficients), kind="stable")
    largest = float(np.max(np.abs(coefficients))) if len(coefficients) else 0.0
    return {NAMES[kept[i]]: round(float(coefficients[i]), 4) for i in order
            if abs(coefficients[i]) > 0.02 * largest}


def analyse(jacobian) -> Identifiability:
    """The identifiable parameters of a stacked Jacobian (3N, 57)."""
    jacobian = np.asarray(jacobian, dtype=float)
    norms = np.linalg.norm(jacobian, axis=0)
    scaled = jacobian / np.where(norms > 0.0, norms, 1.0)
    basis = np.zeros((jacobian.shape[0], 0))
    kept = []
    for index in PREFERENCE:
        column = scaled[:, index] if norms[index] > 0.0 else np.zeros(jacobian.shape[0])
        left = column - basis @ (basis.T @ column)
        left -= basis @ (basis.T @ left)  # twice: Gram-Schmidt keeps its orthogonality
        size = float(np.linalg.norm(left))
        if size > RANK_TOLERANCE:
            basis = np.column_stack([basis, left / size])
            kept.append(index)
    values = np.linalg.svd(scaled, compute_uv=False)
    values = np.concatenate([values, np.zeros(max(0, len(NAMES) - len(values)))])
    fixed = tuple(sorted(set(range(len(NAMES))) - set(kept)))
    kept = sorted(kept)
    return Identifiability(tuple(kept), fixed, tuple(float(v) for v in values),
                           tuple((NAMES[i], _equivalent(jacobian, kept, i)) for i in fixed))


def observability_index(jacobian, free) -> float:
    """Borm and Menq's O1 = (s_1 ... s_m)^(1/m) / sqrt(N) of the free parameters' columns (not
    scaled: metres per metre and metres per radian), N the number of measured poses."""
    jacobian = np.asarray(jacobian, dtype=float)[:, list(free)]
    values = np.linalg.svd(jacobian, compute_uv=False)
    if values.size == 0 or values[-1] <= 0.0:
        return 0.0
    return float(np.exp(np.mean(np.log(values))) / np.sqrt(jacobian.shape[0] / 3))
