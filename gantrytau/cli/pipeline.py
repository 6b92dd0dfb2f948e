"""`gantrytau regenerate`, `generate` and `fmu`: the pipeline run for the package's own machine,
for a machine folder of your own, and for the FMUs with your path program built in."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from gantrytau.cli.common import UsageError, drive_train_argument, dump, geometry_argument, path_program_argument
from gantrytau.core import resources
from gantrytau.core.files import write_atomically
from gantrytau.machine.folder import load_machine, resolve
from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry
from gantrytau.path.program import PATHS

# the derivation (SymPy) and the builds are imported by the commands that use them: `gantrytau
# ik` need not load a CAS


def cmd_regenerate(args) -> int:
    from gantrytau.codegen.render import GENERATED, regenerate

    if args.machine is not None:
        raise UsageError("regenerate rewrites the package's own generated/; for a machine folder run "
                         "`gantrytau generate --geometry FILE --out DIR` again")
    if args.output is None and not resources.is_checkout():
        raise UsageError("without --output, regenerate rewrites generated/ of a source checkout, and this "
                         f"gantrytau is installed ({GENERATED}): give --output DIR, or make a folder for your own "
                         "machine with `gantrytau generate --geometry FILE --out DIR`")
    destination = Path(args.output) if args.output else GENERATED
    if destination.exists() and not destination.is_dir():  # before the derivation, which takes seconds
        raise UsageError(f"--output {destination}: not a folder")
    geometry = load_geometry(args.geometry or DEFAULT_GEOMETRY_FILE)
    written = [str(path) for path in regenerate(geometry, destination)]
    if args.json:
        print(dump({"out": str(destination), "geometry_hash": geometry.content_hash(), "wrote": written}))
    else:
        print("\n".join(f"wrote {path}" for path in written))
    return 0


def cmd_fmu(args) -> int:
    """`gantrytau fmu --path FILE [--geometry FILE] --out DIR`: the four FMUs (and the dynamic
    plant's two, where the machine has a mass model) and the SSP with a
    user's path program, which the controller runs by default and whose length is their default
    experiment; --geometry builds them for that geometry (through a machine folder made for it)."""
    from gantrytau.fmu.build import build_all, user_path
    from gantrytau.fmu.ssp import build_ssp
    from gantrytau.machine.generate import generate_machine

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: not a folder")
    with tempfile.TemporaryDirectory(prefix="gantrytau-fmu-") as work:
        if args.geometry is not None:
            folder = Path(work) / "machine"
            # the kinematics only: the folder's own FMUs would be built without the path, then dropped
            generate_machine(args.geometry, folder, DEFAULT_DRIVE_TRAIN_FILE, fmus=False)
            machine = load_machine(folder)
        else:
            machine = resolve(args.machine)
        program = user_path(args.path, machine)
        out.mkdir(parents=True, exist_ok=True)
        written = build_all(out, machine=machine, program=program)
        written.append(build_ssp(out, stop_time=program.total_time))
    if args.json:
        print(dump({"out": str(out), "path": program.name, "total_time_s": program.total_time,
                    "wrote": [str(path) for path in written]}))
        return 0
    for path in written:
        print(f"wrote {path}")
    print(f"path {program.name!r} ({program.total_time:.3f} s) is the controller's default; the shipped "
          "short_path and long_path are there too")
    return 0


def cmd_generate(args) -> int:
    from gantrytau.machine.generate import generate_machine

    manifest = generate_machine(args.geometry, args.out, args.drive_train or DEFAULT_DRIVE_TRAIN_FILE,
                                progress=lambda step: print(f"gantrytau generate: {step} ...", file=sys.stderr, flush=True))
    if args.json:
        print(dump({"out": str(args.out), "geometry_file": manifest["geometry_file"],
                    "geometry_hash": manifest["geometry_hash"], "files": sorted(manifest["files"]),
                    "toolchain": manifest["toolchain"]}))
        return 0
    print(f"wrote {args.out}: geometry {manifest['geometry_file']} ({manifest['geometry_hash']}), "
          f"{len(manifest['files'])} files, built with {manifest['toolchain']}")
    return 0


def register_regenerate(sub) -> None:
    regen = sub.add_parser("regenerate", help="derive and emit generated/ from a geometry file")
    regen.add_argument("--geometry", metavar="FILE", type=geometry_argument,
                       help="geometry TOML (default: the shipped one, gantry_tau_default)")
    regen.add_argument("--out", "--output", dest="output", metavar="DIR", help="write here instead of generated/")
    regen.add_argument("--json", action="store_true", help="print the files written as JSON")
    regen.set_defaults(run=cmd_regenerate)


def register_generate(sub) -> None:
    generate = sub.add_parser("generate", help="a self-contained folder for your own machine: C sources, CMake "
                                               "package, pkg-config file, compiled library, manifest")
    generate.add_argument("--geometry", metavar="FILE", required=True, type=geometry_argument,
                          help="geometry TOML, or `default` (the shipped one; `gantrytau init` copies it to edit)")
    generate.add_argument("--drive-train", metavar="FILE", type=drive_train_argument,
                          help="drive train TOML (default: the shipped one)")
    generate.add_argument("--out", metavar="DIR", required=True, help="the machine folder (new, empty or a previous one)")
    generate.add_argument("--json", action="store_true", help="print the folder's geometry, files and toolchain as JSON")
    generate.set_defaults(run=cmd_generate)


def register_fmu(sub) -> None:
    fmu = sub.add_parser("fmu", help="the controller and plant FMUs (FMI 2 and 3) and GantryTau.ssp with your path "
                                     "program built in")
    fmu.add_argument("--path", required=True, metavar="PATH.toml", type=path_program_argument,
                     help="path program (a file, or a shipped one by name); its file's stem names it")
    fmu.add_argument("--geometry", metavar="FILE", type=geometry_argument,
                     help="build for this geometry (default: the machine's)")
    fmu.add_argument("--out", required=True, metavar="DIR", help="the folder for the FMUs and GantryTau.ssp")
    fmu.add_argument("--json", action="store_true", help="print the files written as JSON")
    fmu.set_defaults(run=cmd_fmu)


SEED_PATHS = ("long_path.toml", "short_path.toml")


def cmd_init(args) -> int:
    """Editable copies of the shipped geometry, drive train and paths: a machine of one's own
    starts from them (`gantrytau generate --geometry DIR/geometry.toml --out DIR/machine`)."""
    folder = Path(args.folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: not a folder")
    # the seed's two paths, where a machine of one's own starts (fast_path, for the dynamics, is
    # there by name: `gantrytau plan fast_path`)
    copies = {"geometry.toml": DEFAULT_GEOMETRY_FILE, "drive_train.toml": DEFAULT_DRIVE_TRAIN_FILE,
              **{p.name: p for p in sorted(PATHS.glob("*.toml")) if p.name in SEED_PATHS}}
    there = sorted(name for name in copies if (folder / name).exists())
    if there and not args.force:
        raise UsageError(f"{folder}: {', '.join(there)} {'is' if len(there) == 1 else 'are'} there already; "
                         "give --force to write over them")
    folder.mkdir(parents=True, exist_ok=True)
    written = [str(write_atomically(folder / name, source.read_text(encoding="utf-8"))) for name, source in copies.items()]
    if args.json:
        print(dump({"out": str(folder), "wrote": written}))
        return 0
    print("\n".join(f"wrote {name}" for name in written))
    print(f"next: edit {folder / 'geometry.toml'}, then `gantrytau generate --geometry {folder / 'geometry.toml'} "
          f"--out {folder / 'machine'}`")
    return 0


def register_init(sub) -> None:
    init = sub.add_parser("init", help="editable copies of the shipped geometry, drive train and path programs, to "
                                       "start a machine of your own from")
    init.add_argument("folder", nargs="?", default=".", metavar="DIR", help="where to write them (default: here)")
    init.add_argument("--force", action="store_true", help="write over files of those names")
    init.add_argument("--json", action="store_true", help="print the files written as JSON")
    init.set_defaults(run=cmd_init)
