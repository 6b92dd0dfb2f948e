"""The backends of a machine: its C library (default, unlimited, or a machine folder's own) and
its Python twin, chosen here so that a Machine stays what it is, files and their checks, and
knows nothing of the code that runs them."""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

from gantrytau.core import resources
from gantrytau.kinematics import c_backend, python_twin
from gantrytau.kinematics.c_backend import CLibrary
from gantrytau.machine import default_kernels
from gantrytau.machine.machine import Machine


def c_library(machine: Machine, limits: bool = True) -> CLibrary:
    """The machine's C library, its geometry checked at load; without limits, one compiled from
    the same sources with -DGT_HAS_LIMITS=0 (the kinematics alone)."""
    if not limits:
        return c_backend.unlimited(tuple(machine.c_sources), tuple(machine.c_headers), machine.kernels.GEOMETRY_HASH)
    if machine.library is None:
        return c_backend.default()
    return _folder_library(machine.library, machine.kernels.GEOMETRY_HASH, machine.name)


def python_solver(machine: Machine, limits: bool = True):
    """The Python twin over the machine's kernels (the module itself for the default machine)."""
    if not limits:
        return python_twin.PythonSolver(machine.kernels, limits=False)
    return python_twin if machine.kernels is default_kernels else python_twin.PythonSolver(machine.kernels)


def backend(machine: Machine, name: str, limits: bool = True):
    """The functions of backend "c" or "python" (ik, ik_all, ik_track, jacobians, ...); without
    limits, the mechanism's kinematics alone (no solution refused past the machine's limits)."""
    return c_library(machine, limits) if name == "c" else python_solver(machine, limits)


def dynamics_backend(machine: Machine, name: str, limits: bool = True) -> CLibrary | None:
    """The inverse dynamics' compiled code: the machine's C library (its gt_inverse_dynamics and
    gt_inverse_dynamics_at) for backend "c", None for "python" (gantrytau/dynamics/inverse.py's
    twin, over the machine's generated Python kernels)."""
    if name not in ("c", "python"):
        raise ValueError(f"backend is 'c' or 'python', not {name!r}")
    return c_library(machine, limits) if name == "c" else None


_libraries: dict[str, object] = {}


def _folder_library(path: Path, geometry_hash: str, name: str):
    """The folder's library, loaded once per content: through a link named by its hash in the
    cache, because the dynamic loader serves a path it has loaded before from memory, and a
    folder generated again in the same place would otherwise keep its first library."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
    if digest not in _libraries:
        _libraries[digest] = CLibrary(_content_link(path, digest), geometry_hash, f"the C library of {name}")
    return _libraries[digest]


def _content_link(path: Path, digest: str) -> Path:
    """A link to path named by its content in the cache; path itself when the cache cannot be
    written (a read-only home): then only a folder generated again in the same place, in the
    same process, would keep its first library."""
    link = resources.cache_folder("machines") / f"libgantrytau-{digest}.so"
    try:
        if not (link.exists() and link.resolve() == path.resolve()):
            link.parent.mkdir(parents=True, exist_ok=True)
            temporary = link.with_name(f".{link.name}.{os.getpid()}")
            temporary.unlink(missing_ok=True)
            temporary.symlink_to(path.resolve())
            os.replace(temporary, link)
    except OSError:
        return path
    return link
