"""The machine's mobility from its joint table: the Chebychev-Grubler-Kutzbach count (seed eq. 2.1).

    l = d (n - 1 - j) + sum f_i,   d = 6 (spatial)

n counts the rigid bodies including the ground, j the joints and f_i the freedoms of joint i,
all taken from the geometry's joint table (`Geometry.joints`). The seed's eq. 2.2 is the same
count written with the number of legs L = j - n + 2 (one more than the independent loops
j - n + 1): l = 6 - 6 L + sum f_i. For the default table n = 13, j = 17, L = 6, sum f = 35
(docs/model.md#erratum-2), so l = 5; with the telescopic links C and F locked, l = 3.

Locking a joint (the 3-DoF configuration locks the telescopic links' prismatic joints at their
locked length) makes it rigid: its freedoms leave the sum, it is no longer a joint, and the two
bodies it joined become one body. Each lock therefore takes n and j down by one (d (n - 1 - j)
is unchanged) and the sum down by the joint's f, so l falls by f: by 1 for each prismatic
joint, 5 - 1 - 1 = 3 for C and F. This is the same count as keeping the locked joint as a joint
with 0 freedoms. The bodies are merged by union, so a locked joint whose two bodies are already
one rigid body (a loop of locked joints) removes only itself and its freedoms: it adds no
constraint, where a 0-freedom joint would count 6 redundant ones.

Kutzbach's count is a lower bound on the true mobility when constraints are redundant (special
geometry, such as parallel links); it is what the seed uses and what this module reports.
"""
from __future__ import annotations

from dataclasses import dataclass

from gantrytau.core.errors import UserError
from gantrytau.model.geometry import TELESCOPIC_LINKS, Geometry

SPATIAL = 6  # d: the freedoms of a free rigid body in space


class MobilityError(UserError):
    """A mobility that cannot be counted: no joint table, or a locked joint it does not have."""


@dataclass(frozen=True)
class Mobility:
    mobility: int                    # l
    bodies: int                      # n, including the ground (after locked joints merge bodies)
    joints: int                      # j, the joints that are not locked
    freedoms: int                    # sum f_i over those joints
    locked: tuple[str, ...]          # the locked joints, by name
    d: int = SPATIAL

    @property
    def loops(self) -> int:
        """Independent closed loops of the (connected) joint graph: j - n + 1."""
        return self.joints - self.bodies + 1

    @property
    def legs(self) -> int:
        """L of the seed's eq. 2.2: loops + 1 (6 for this machine)."""
        return self.loops + 1

    @property
    def formula(self) -> str:
        return (f"l = {self.d} ({self.bodies} - 1 - {self.joints}) + {self.freedoms} = {self.mobility}")

    def as_dict(self) -> dict:
        return {"mobility": self.mobility, "bodies": self.bodies, "joints": self.joints, "freedoms": self.freedoms,
                "d": self.d, "loops": self.loops, "legs": self.legs, "locked": list(self.locked),
                "formula": self.formula}


def _joint_table(geometry: Geometry):
    if geometry.joints is None:
        raise MobilityError(f"{geometry.source_file}: the geometry has no joint table ([joints.NAME]); "
                            "its mobility cannot be counted")
    return geometry.joints


def telescopic_joints(geometry: Geometry) -> tuple[str, ...]:
    """The joints the 3-DoF configuration locks: those driven by the telescopic links' actuators
    (q4 = length of C, q5 = length of F), in table order."""
    actuators = {f"q{q}" for q in TELESCOPIC_LINKS.values()}
    return tuple(j.name for j in _joint_table(geometry) if j.actuator in actuators)


def mobility(geometry: Geometry, locked=()) -> Mobility:
    """l = 6 (n - 1 - j) + sum f_i of the geometry's joint table, with the joints named in `locked`
    made rigid (module docstring: the two bodies become one, the joint and its freedoms leave)."""
    joints = _joint_table(geometry)
    if isinstance(locked, str):
        locked = (locked,)
    names = {j.name for j in joints}
    for name in locked:
        if name not in names:
            raise MobilityError(f"locked joint {name!r}: not in the joint table "
                                f"(joints: {', '.join(j.name for j in joints)})")
    locked = tuple(dict.fromkeys(locked))
    parent: dict[str, str] = {}

    def root(body: str) -> str:
        parent.setdefault(body, body)
        while parent[body] != body:
            parent[body] = parent[parent[body]]
            body = parent[body]
        return body

    for joint in joints:
        a, b = (root(body) for body in joint.bodies)
        if joint.name in locked:
            parent[a] = b
    bodies = len({root(body) for body in parent})
    free = [j for j in joints if j.name not in locked]
    freedoms = sum(j.freedoms for j in free)
    count = SPATIAL * (bodies - 1 - len(free)) + freedoms
    return Mobility(mobility=count, bodies=bodies, joints=len(free), freedoms=freedoms, locked=locked)


def configurations(geometry: Geometry) -> dict[str, Mobility]:
    """The machine's two configurations (seed section 2.2): 5-DoF, and 3-DoF with C and F locked."""
    return {"5dof": mobility(geometry), "3dof": mobility(geometry, telescopic_joints(geometry))}
