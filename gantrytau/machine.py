"""The machine the generated code was made for: its geometry (generated/geometry.toml, copied
there by `gantrytau regenerate`), checked against the hash the generated C and Python record.

Every consumer that needs the geometry besides the kernels (the FMU build: q_start, the home
pose) reads it from here, so the code and its geometry cannot come apart; a mismatch names the
files that disagree.
"""
from __future__ import annotations

from pathlib import Path

from .errors import UserError
from .generated import kernels
from .geometry import Geometry, load_geometry

GENERATED_GEOMETRY = Path(__file__).resolve().parent.parent / "generated" / "geometry.toml"
KERNELS_MODULE = "generated/python/kernels.py"


class GeometryMismatch(UserError):
    """Generated files (or a geometry file) that were not made from the same geometry."""


def check_same_geometry(found_hash: str, found_where: str) -> None:
    """found_hash (of found_where) must be the hash the generated Python kernels record."""
    if found_hash != kernels.GEOMETRY_HASH:
        raise GeometryMismatch(
            f"{found_where} was made from geometry {found_hash}, but {KERNELS_MODULE} from "
            f"{kernels.GEOMETRY_HASH} ({kernels.GEOMETRY_FILE}): run `gantrytau regenerate` (make regenerate)")


def generated_geometry(path: Path | None = None) -> Geometry:
    """The geometry the generated code was made from, checked against the code."""
    path = GENERATED_GEOMETRY if path is None else path
    geometry = load_geometry(path)
    check_same_geometry(geometry.content_hash(), str(path))
    return geometry
