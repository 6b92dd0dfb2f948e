"""A machine: one geometry and everything made for it (C sources and library, Python kernels,
drive train, FMUs), checked to belong together.

Two kinds exist. The default machine is the package's own: generated/ (its geometry copy
generated/geometry.toml, written by `gantrytau regenerate`), runtime/c, and in an installed
wheel the prebuilt library and FMUs. A machine folder is what `gantrytau generate` writes for a
geometry of your own; its manifest lists a hash of every file, and a folder whose files do not
match it is refused. Every consumer that needs the geometry besides the kernels (the FMU build:
q_start, the home pose; the plant; the pre-flight) reads it from the machine, so the code and
its geometry cannot come apart; a mismatch names the files that disagree.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from types import ModuleType

from gantrytau.core import resources
from gantrytau.model.drive_train import DriveTrain, load_drive_train
from gantrytau.core.errors import UserError
from gantrytau.machine import default_kernels as kernels
from gantrytau.model.geometry import Geometry, load_geometry

GENERATED_GEOMETRY = resources.folder("generated") / "geometry.toml"
KERNELS_MODULE = "generated/python/kernels.py"

# the machine folder's layout (gantrytau/machine_folder.py writes it)
MANIFEST = "manifest.json"
# 2: the arm-3 kernels take links D and E at q3 = X (arm3_coefficients, polished on s = q3 - X);
# a format-1 folder's Python kernels would give q3 off by X with this solver, so it is refused
FORMAT = "gantrytau-machine 2"
FOLDER_LAYOUT = {"geometry": "geometry.toml", "drive_train": "drive_train.toml", "kernels": "python/kernels.py",
                 "kernels_3dof": "python/kernels_3dof.py",
                 "library": "lib/libgantrytau.so", "fmu": "fmu"}
# The C of every machine, the one list the others derive from. The hand-written files (runtime/c;
# a machine folder's src/): the translation units, and what gantrytau.c includes (its parts, one
# unit: see there), copied and hashed with it but never compiled alone. The generated headers:
# the public ones (a machine folder's include/) and the kernels (its src/).
RUNTIME_SOURCES = ("gantrytau.c", "gantrytau_path.c", "gantrytau_batch.c")
RUNTIME_INCLUDES = ("gantrytau_internal.h", "gantrytau_roots.inc", "gantrytau_arm3.inc", "gantrytau_limits.inc",
                    "gantrytau_actuators.inc", "gantrytau_ik.inc", "gantrytau_jacobians.inc", "gantrytau_fk.inc")
PUBLIC_HEADERS = ("gantrytau.h", "gantrytau_path.h", "gantrytau_batch.h")
KERNELS_HEADER = "gantrytau_kernels.h"
FOLDER_SOURCES = tuple(f"src/{name}" for name in RUNTIME_SOURCES)
# everything the sources include; the first the folder's public headers (include/, the -I)
FOLDER_HEADERS = (*(f"include/{name}" for name in PUBLIC_HEADERS), f"src/{KERNELS_HEADER}",
                  *(f"src/{name}" for name in RUNTIME_INCLUDES))


class GeometryMismatch(UserError):
    """Generated files (or a geometry file) that were not made from the same geometry."""


class MachineFolderError(UserError):
    """A --machine folder that is missing, not a machine folder, or changed since it was generated."""


def check_same_geometry(found_hash: str, found_where: str, expected_hash: str | None = None,
                        expected_where: str | None = None) -> None:
    """found_hash (of found_where) must be the hash the machine's Python kernels record (default:
    the package's generated/python/kernels.py)."""
    if expected_hash is None:
        expected_hash, expected_where = kernels.GEOMETRY_HASH, f"{KERNELS_MODULE} ({kernels.GEOMETRY_FILE})"
    if found_hash != expected_hash:
        advice = ("run `gantrytau regenerate` (make regenerate)" if expected_where.startswith(KERNELS_MODULE)
                  else "generate the machine folder again (gantrytau generate)")
        raise GeometryMismatch(f"{found_where} was made from geometry {found_hash}, but {expected_where} from "
                               f"{expected_hash}: {advice}")


def generated_geometry(path: Path | None = None) -> Geometry:
    """The geometry the package's generated code was made from, checked against the code."""
    path = GENERATED_GEOMETRY if path is None else path
    geometry = load_geometry(path)
    check_same_geometry(geometry.content_hash(), str(path))
    return geometry


@dataclass(frozen=True)
class Machine:
    """The files of one machine; the geometry, drive train and backends are loaded on first use."""

    name: str                        # for messages: "the default machine" or "machine folder DIR"
    geometry_file: Path
    drive_train_file: Path
    kernels: ModuleType
    kernels_where: str
    c_sources: tuple[Path, ...]      # the translation units: the solvers, the planner, the batches
    c_headers: tuple[Path, ...]      # what they include: the generated headers, gantrytau.c's parts
    library: Path | None             # compiled for this platform (None: the default machine's lookup)
    fmu_folder: Path | None          # its four FMUs (None: built on demand into the cache)
    folder: Path | None = None       # a machine folder's root

    @cached_property
    def geometry(self) -> Geometry:
        geometry = load_geometry(self.geometry_file)
        check_same_geometry(geometry.content_hash(), str(self.geometry_file), self.kernels.GEOMETRY_HASH,
                            self.kernels_where)
        return geometry

    @cached_property
    def drive_train(self) -> DriveTrain:
        return load_drive_train(self.drive_train_file)

    def c_library(self, limits: bool = True):
        """The C library (gantrytau.c_backend.CLibrary), its geometry checked at load; without
        limits, one compiled from the same sources with -DGT_HAS_LIMITS=0 (the kinematics alone)."""
        from gantrytau.kinematics import c_backend

        if not limits:
            return c_backend.unlimited(tuple(self.c_sources), tuple(self.c_headers), self.kernels.GEOMETRY_HASH)
        if self.library is None:
            return c_backend.default()
        return self._folder_library

    @cached_property
    def _folder_library(self):
        # once per machine: every Kinematics of it (a drawing per animation frame) shares it
        return _folder_library(self.library, self.kernels.GEOMETRY_HASH, self.name)

    def python_solver(self, limits: bool = True):
        from gantrytau.kinematics import python_twin as solver

        if not limits:
            return solver.PythonSolver(self.kernels, limits=False)
        return solver if self.kernels is kernels else solver.PythonSolver(self.kernels)

    def backend(self, name: str, limits: bool = True):
        """The functions of backend "c" or "python" (ik, ik_all, ik_track, jacobians, ...); without
        limits, the mechanism's kinematics alone (no solution refused past the machine's limits)."""
        return self.c_library(limits) if name == "c" else self.python_solver(limits)

    @cached_property
    def general_3dof(self):
        """The machine in its 3-DoF configuration (gantrytau.three_dof.General3DoF over its
        generated 3-DoF kernels; their geometry checked as the 5-DoF kernels')."""
        from gantrytau.kinematics.three_dof import General3DoF

        if self.folder is None:
            from gantrytau.machine import default_kernels_3dof as module
            where = "generated/python/kernels_3dof.py"
        else:
            path = self.folder / FOLDER_LAYOUT["kernels_3dof"]
            module = _import_kernels(path, hashlib.sha256(path.read_bytes()).hexdigest()[:16])
            where = str(path)
        check_same_geometry(module.GEOMETRY_HASH, where, self.kernels.GEOMETRY_HASH, self.kernels_where)
        return General3DoF(module)


def default_machine() -> Machine:
    """The package's own machine (the repository's generated/ in a checkout)."""
    from gantrytau.kinematics.c_backend import C_HEADERS, C_SOURCES
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE

    return Machine(name="the default machine", geometry_file=GENERATED_GEOMETRY,
                   drive_train_file=DEFAULT_DRIVE_TRAIN_FILE, kernels=kernels,
                   kernels_where=f"{KERNELS_MODULE} ({kernels.GEOMETRY_FILE})", c_sources=C_SOURCES,
                   c_headers=C_HEADERS, library=None, fmu_folder=None)


def _hashed(relative: Path) -> bool:
    """Every file of the folder but the manifest, Python's byte-code caches and a CMake build
    tree the user made inside it (cmake -B build)."""
    return relative.as_posix() != MANIFEST and "__pycache__" not in relative.parts and relative.parts[0] != "build"


def file_hashes(folder: Path) -> dict[str, str]:
    """sha256 of the folder's files, by relative path."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and _hashed(p.relative_to(folder))}


def read_manifest(folder: Path) -> dict:
    """The folder's manifest, checked: the format this package writes, and every file present
    with the hash it had when the folder was generated (and no file the manifest does not list)."""
    where = f"--machine {folder}"
    if not folder.exists():
        raise MachineFolderError(f"{where}: no such folder; make one with "
                                 "`gantrytau generate --geometry FILE --out DIR`")
    if not (folder / MANIFEST).is_file():
        raise MachineFolderError(f"{where}: not a machine folder (no {MANIFEST}); make one with "
                                 "`gantrytau generate --geometry FILE --out DIR`")
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        recorded = dict(manifest["files"])
        fmt = manifest["format"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise MachineFolderError(f"{where}: {MANIFEST} cannot be read ({error})") from None
    if fmt != FORMAT:
        raise MachineFolderError(f"{where}: {MANIFEST} is of format {fmt!r}, this gantrytau reads {FORMAT!r}; "
                                 "generate the folder again from its geometry.toml with "
                                 "`gantrytau generate --geometry FILE --out DIR`")
    found = file_hashes(folder)
    changed = sorted(name for name in recorded if found.get(name) != recorded[name])
    added = sorted(set(found) - set(recorded))
    if changed or added:
        parts = [f"{', '.join(changed)} {'is' if len(changed) == 1 else 'are'} missing or changed" if changed else "",
                 f"{', '.join(added)} {'is' if len(added) == 1 else 'are'} not in it" if added else ""]
        raise MachineFolderError(f"{where}: the files do not match its {MANIFEST} "
                                 f"({'; '.join(p for p in parts if p)}): generate the folder again")
    return manifest


_loaded: dict[str, Machine] = {}


def load_machine(folder: str | Path) -> Machine:
    """The machine of a folder written by `gantrytau generate`, checked against its manifest."""
    folder = Path(folder).resolve()
    manifest = read_manifest(folder)
    key = f"{folder}:{hashlib.sha256(json.dumps(manifest, sort_keys=True).encode()).hexdigest()}"
    if key not in _loaded:
        machine = folder_machine(folder, f"machine folder {folder}")
        check_same_geometry(str(manifest.get("geometry_hash")), f"{folder / MANIFEST}",
                            machine.kernels.GEOMETRY_HASH, machine.kernels_where)
        machine.geometry  # noqa: B018 - checks the geometry copy against the kernels now
        _loaded[key] = machine
    return _loaded[key]


def folder_machine(folder: Path, name: str) -> Machine:
    """The machine of a folder laid out as `gantrytau generate` writes it (no manifest check:
    load_machine does that; the generator uses this while the folder is being written)."""
    kernels_file = folder / FOLDER_LAYOUT["kernels"]
    module = _import_kernels(kernels_file, hashlib.sha256(kernels_file.read_bytes()).hexdigest()[:16])
    return Machine(name=name, geometry_file=folder / FOLDER_LAYOUT["geometry"],
                   drive_train_file=folder / FOLDER_LAYOUT["drive_train"], kernels=module,
                   kernels_where=str(kernels_file), c_sources=tuple(folder / p for p in FOLDER_SOURCES),
                   c_headers=tuple(folder / p for p in FOLDER_HEADERS), library=folder / FOLDER_LAYOUT["library"],
                   fmu_folder=folder / FOLDER_LAYOUT["fmu"], folder=folder)


def resolve(machine: Machine | str | Path | None) -> Machine:
    """A Machine from what a caller gives: None (the default machine), a folder, or a Machine."""
    if machine is None:
        return default_machine()
    return machine if isinstance(machine, Machine) else load_machine(machine)


def _import_kernels(path: Path, content_hash: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"gantrytau_machine_kernels_{content_hash}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_libraries: dict[str, object] = {}


def _folder_library(path: Path, geometry_hash: str, name: str):
    """The folder's library, loaded once per content: through a link named by its hash in the
    cache, because the dynamic loader serves a path it has loaded before from memory, and a
    folder generated again in the same place would otherwise keep its first library."""
    from gantrytau.kinematics.c_backend import CLibrary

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
