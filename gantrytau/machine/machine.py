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

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from types import ModuleType

from gantrytau.core import resources
from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE, DriveTrain, load_drive_train
from gantrytau.core.errors import UserError
from gantrytau.machine import default_kernels as kernels
from gantrytau.model.geometry import Geometry, load_geometry

GENERATED_GEOMETRY = resources.folder("generated") / "geometry.toml"
KERNELS_MODULE = "generated/python/kernels.py"

# the machine folder's layout (gantrytau/machine/generate.py writes it)
MANIFEST = "manifest.json"
# 2: an ideal machine's (tracks along X, no encoder offsets): the arm-3 kernels take links D and E
# at q3 = X (arm3_coefficients, polished on s' = q3 + o3 - TCP.d3, which is q3 - X there); a
# format-1 folder's Python kernels would give q3 off by X with this solver, so it is refused.
# 3: a non-ideal machine's (tilted tracks, encoder offsets): the arm-3 kernels take D and E at
# s' = q3 + o3 - TCP.d3 = 0 and give the shift q3_at_s0 = TCP.d3 - o3 as an extra output. A reader
# of format 2 would shift by X instead and get q3 wrong, so such a folder has its own number. An
# ideal machine's kernels have no such output: its folder is written, and still read, as format 2.
FORMAT_IDEAL = "gantrytau-machine 2"
FORMAT = "gantrytau-machine 3"
FORMATS = (FORMAT_IDEAL, FORMAT)
FOLDER_LAYOUT = {"geometry": "geometry.toml", "drive_train": "drive_train.toml", "kernels": "python/kernels.py",
                 "kernels_3dof": "python/kernels_3dof.py", "dynamics_kernels": "python/dynamics_kernels.py",
                 "library": "lib/libgantrytau.so", "fmu": "fmu"}
# The C of every machine, the one list the others derive from. The hand-written files (runtime/c;
# a machine folder's src/): the translation units, and what they include (gantrytau.c's parts and
# gantrytau_batch.c's threads, one unit each: see there), copied and hashed with them but never
# compiled alone. The generated headers:
# the public ones (a machine folder's include/) and the kernels (its src/).
RUNTIME_SOURCES = ("gantrytau.c", "gantrytau_path.c", "gantrytau_batch.c")
RUNTIME_INCLUDES = ("gantrytau_internal.h", "gantrytau_roots.inc", "gantrytau_arm3.inc", "gantrytau_limits.inc",
                    "gantrytau_actuators.inc", "gantrytau_ik.inc", "gantrytau_jacobians.inc", "gantrytau_fk.inc",
                    "gantrytau_dynamics.inc", "gantrytau_forward_dynamics.inc", "gantrytau_threads.inc")
PUBLIC_HEADERS = ("gantrytau.h", "gantrytau_path.h", "gantrytau_batch.h")
KERNELS_HEADER = "gantrytau_kernels.h"
DYNAMICS_KERNELS_HEADER = "gantrytau_dynamics_kernels.h"  # the inverse dynamics' (gantrytau_dynamics.inc)
KERNELS_HEADERS = (KERNELS_HEADER, DYNAMICS_KERNELS_HEADER)
FOLDER_SOURCES = tuple(f"src/{name}" for name in RUNTIME_SOURCES)
# everything the sources include; the first the folder's public headers (include/, the -I)
FOLDER_HEADERS = (*(f"include/{name}" for name in PUBLIC_HEADERS), *(f"src/{name}" for name in KERNELS_HEADERS),
                  *(f"src/{name}" for name in RUNTIME_INCLUDES))
# the default machine's: in the package's data folders (a checkout's own, or the wheel's copies)
RUNTIME_C = resources.folder("runtime") / "c"
GENERATED_C = resources.folder("generated") / "c"
DEFAULT_C_SOURCES = tuple(RUNTIME_C / name for name in RUNTIME_SOURCES)
DEFAULT_C_HEADERS = (*(GENERATED_C / name for name in (*PUBLIC_HEADERS, *KERNELS_HEADERS)),
                     *(RUNTIME_C / name for name in RUNTIME_INCLUDES))


def kernels_shift_q3(kernels: ModuleType) -> bool:
    """Whether the Python kernels give arm 3's shift q3_at_s0 (a non-ideal machine's do)."""
    return "q3_at_s0" in kernels.Arm3Coefficients._fields


def folder_format(kernels: ModuleType) -> str:
    """The format of a machine folder with these kernels: 3 if they give q3_at_s0, else 2."""
    return FORMAT if kernels_shift_q3(kernels) else FORMAT_IDEAL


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

    @cached_property
    def dynamics_kernels(self) -> ModuleType:
        """The inverse dynamics' kernels (generated beside the kinematics', of the same geometry)."""
        if self.folder is None:
            from gantrytau.machine import default_dynamics_kernels as module
            where = "generated/python/dynamics_kernels.py"
        else:
            path = self.folder / FOLDER_LAYOUT["dynamics_kernels"]
            if not path.is_file():
                raise MachineFolderError(f"{self.name}: no {FOLDER_LAYOUT['dynamics_kernels']} (written by a "
                                         "gantrytau before the inverse dynamics): generate the folder again")
            module = _module_from(path)
            where = str(path)
        check_same_geometry(module.GEOMETRY_HASH, where, self.kernels.GEOMETRY_HASH, self.kernels_where)
        return module


def _module_from(path: Path) -> ModuleType:
    """A generated Python module of a machine folder, by its content (as folder.import_kernels)."""
    import hashlib
    import importlib.util

    name = f"gantrytau_machine_module_{hashlib.sha256(path.read_bytes()).hexdigest()[:16]}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def default_machine() -> Machine:
    """The package's own machine (the repository's generated/ in a checkout)."""
    return Machine(name="the default machine", geometry_file=GENERATED_GEOMETRY,
                   drive_train_file=DEFAULT_DRIVE_TRAIN_FILE, kernels=kernels,
                   kernels_where=f"{KERNELS_MODULE} ({kernels.GEOMETRY_FILE})", c_sources=DEFAULT_C_SOURCES,
                   c_headers=DEFAULT_C_HEADERS, library=None, fmu_folder=None)
