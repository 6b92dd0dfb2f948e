"""Machine folders (what `gantrytau generate` writes): the manifest that lists a hash of every
file, checked before a folder is used, and the folder's machine loaded from its files."""
from __future__ import annotations

import hashlib
import importlib.util
import json
from pathlib import Path
from types import ModuleType

from gantrytau.machine.machine import (FOLDER_HEADERS, FOLDER_LAYOUT, FOLDER_SOURCES, FORMATS, MANIFEST, Machine,
                                       MachineFolderError, check_same_geometry, default_machine, folder_format)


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
    if fmt not in FORMATS:
        readable = " or ".join(map(repr, FORMATS))
        raise MachineFolderError(f"{where}: {MANIFEST} is of format {fmt!r}, this gantrytau reads {readable}; "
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
        _check_format_of_kernels(folder, manifest["format"], machine)
        _loaded[key] = machine
    return _loaded[key]


def _check_format_of_kernels(folder: Path, fmt: str, machine: Machine) -> None:
    """The manifest's format must be the one its kernels call for: a format-2 folder whose kernels
    shift q3 by q3_at_s0 (or a format-3 one whose kernels do not) was not written by gantrytau."""
    expected = folder_format(machine.kernels)
    if fmt != expected:
        raise MachineFolderError(f"--machine {folder}: {MANIFEST} says format {fmt!r}, but its kernels "
                                 f"({machine.kernels_where}) are of format {expected!r}: generate the folder again")


def folder_machine(folder: Path, name: str) -> Machine:
    """The machine of a folder laid out as `gantrytau generate` writes it (no manifest check:
    load_machine does that; the generator uses this while the folder is being written)."""
    kernels_file = folder / FOLDER_LAYOUT["kernels"]
    module = import_kernels(kernels_file, hashlib.sha256(kernels_file.read_bytes()).hexdigest()[:16])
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


def import_kernels(path: Path, content_hash: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"gantrytau_machine_kernels_{content_hash}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
