"""The tracks and carts as `gantrytau draw` draws them and `gantrytau mjcf` models them
(design/general-geometry.md): track k runs along its direction d_k (the geometry's [tracks];
+X on the ideal machine) through the centroid of its cart's base offsets, and the cart's centre
is that centroid + (q + o) d_k, q the encoder reading and o its offset.

In floats, written so that on the ideal machine (d = (1, 0, 0), o = 0) every value is exactly
the one the X-only code gave: x + 0.0 * anything adds nothing.
"""
from __future__ import annotations

IDEAL_AXIS = (1.0, 0.0, 0.0)


def track_direction(geometry, cart: int) -> tuple[float, float, float]:
    """The unit direction of cart `cart`'s track (1, 2, 3), as floats."""
    return tuple(float(c) for c in geometry.direction(cart))


def encoder_offset(geometry, actuator: int) -> float:
    """The offset of encoder q`actuator` (1..5), m: the modelled value is the reading plus it."""
    return float(geometry.encoder_offset(actuator))


def cart_centre(mean, direction, reading: float, offset: float) -> list[float]:
    """Where the cart is: mean + (reading + offset) * direction."""
    travel = reading + offset
    return [m + travel * d for m, d in zip(mean, direction)]


def point_at_x(mean, direction, x: float) -> list[float]:
    """The point of the track through `mean` along `direction` whose X is exactly x (the tracks
    are drawn over one X extent; every direction is within 0.2 rad of +X, so d_x > 0)."""
    along = (x - mean[0]) / direction[0]
    return [x, mean[1] + along * direction[1], mean[2] + along * direction[2]]
