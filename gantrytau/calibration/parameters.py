"""The error model's parameters (docs/guides/calibration.md#parameters): every geometric value a
machine as built can get wrong, and the laser tracker's frame.

    A.platform_offset.x ... F.platform_offset.z   18  m, platform frame
    A.base_offset.x ... F.base_offset.z           18  m, machine frame
    A.length, B.length, D.length, E.length         4  m (C and F are telescopic: q4, q5)
    track1.tilt_e2 ... track3.tilt_e3              6  rad: d = (d0 + a e2 + b e3) / sqrt(1 + a^2 + b^2)
                                                      in the nominal track's frame (d0, e2, e3)
    q1.encoder_offset ... q5.encoder_offset        5  m: the modelled value is q + offset
    tracker.rx, ry, rz, tx, ty, tz                 6  rad, m: the tracker frame, a rotation vector
                                                      and a translation applied after a reference
                                                      frame (T = [Rot(r) R0 | t0 + t])

The machine's 51 come first, in that order; a vector of them is `theta`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.model.geometry import ACTUATORS, LINK_NAMES, TELESCOPIC_LINKS, TRACK_NAMES, Geometry, track_frame

FIXED_LINKS = tuple(name for name in LINK_NAMES if name not in TELESCOPIC_LINKS)
AXES = "xyz"
TRACKER = ("tracker.rx", "tracker.ry", "tracker.rz", "tracker.tx", "tracker.ty", "tracker.tz")


def _machine_names() -> tuple[str, ...]:
    names = [f"{link}.platform_offset.{axis}" for link in LINK_NAMES for axis in AXES]
    names += [f"{link}.base_offset.{axis}" for link in LINK_NAMES for axis in AXES]
    names += [f"{link}.length" for link in FIXED_LINKS]
    names += [f"track{cart}.tilt_{axis}" for cart in (1, 2, 3) for axis in ("e2", "e3")]
    names += [f"{actuator}.encoder_offset" for actuator in ACTUATORS]
    return tuple(names)


MACHINE = _machine_names()
NAMES = MACHINE + TRACKER
# where each group starts in theta
PLATFORM, BASE, LENGTHS, TILTS, OFFSETS = 0, 18, 36, 40, 46
UNITS = {name: ("rad" if ".tilt_" in name or name in TRACKER[:3] else "m") for name in NAMES}


@dataclass(frozen=True)
class MachineArrays:
    """The identification kernel's geometry arguments for one theta."""
    platform: np.ndarray     # (18,)
    base: np.ndarray         # (18,)
    lengths: np.ndarray      # (4,)
    directions: np.ndarray   # (9,): d1, d2, d3
    offsets: np.ndarray      # (5,)
    direction_tilts: np.ndarray  # (3, 3, 2): d(d_c)/d(tilt_e2, tilt_e3)


class ErrorModel:
    """The parameters of one nominal geometry: their nominal values and the map to the kernel's
    arguments."""

    def __init__(self, geometry: Geometry):
        self.geometry = geometry
        links = [geometry.link(name) for name in LINK_NAMES]
        nominal = [float(v) for link in links for v in link.platform_offset]
        nominal += [float(v) for link in links for v in link.base_offset]
        nominal += [float(geometry.link(name).length) for name in FIXED_LINKS]
        nominal += [0.0] * 6
        nominal += [float(geometry.encoder_offset(j)) for j in range(1, 6)]
        self.nominal = np.array(nominal)
        # each nominal track's frame (d0, e2, e3), the tilts' reference
        self.track_frames = np.array([[[float(v) for v in column] for column in track_frame(geometry.direction(cart))]
                                      for cart in (1, 2, 3)])

    def arrays(self, theta) -> MachineArrays:
        theta = np.asarray(theta, dtype=float)
        directions, tilts = [], []
        for cart in range(3):
            d0, e2, e3 = self.track_frames[cart]
            a, b = theta[TILTS + 2 * cart], theta[TILTS + 2 * cart + 1]
            norm = np.sqrt(1.0 + a * a + b * b)
            d = (d0 + a * e2 + b * e3) / norm
            directions.append(d)
            # d(n/|n|)/da = (e2 - d (d . e2)) / |n| with n = d0 + a e2 + b e3
            tilts.append(np.stack([(e2 - d * (d @ e2)) / norm, (e3 - d * (d @ e3)) / norm], axis=-1))
        return MachineArrays(theta[PLATFORM:BASE].copy(), theta[BASE:LENGTHS].copy(), theta[LENGTHS:TILTS].copy(),
                             np.concatenate(directions), theta[OFFSETS:OFFSETS + 5].copy(), np.array(tilts))

    def direction(self, theta, cart: int) -> np.ndarray:
        """Track `cart`'s unit direction (1..3) for theta."""
        return self.arrays(theta).directions[3 * (cart - 1):3 * cart]


def group_of(name: str) -> str:
    """`platform_offset`, `base_offset`, `length`, `tilt`, `encoder_offset` or `tracker`."""
    if name.startswith("tracker."):
        return "tracker"
    if ".tilt_" in name:
        return "tilt"
    return name.split(".")[1]


TRACK_OF_TILT = {f"track{cart}": TRACK_NAMES[cart - 1] for cart in (1, 2, 3)}
