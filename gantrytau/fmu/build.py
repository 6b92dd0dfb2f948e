"""Build the controller and plant FMUs (FMI 2.0 and 3.0) from the variable tables.

Per FMU: render modelDescription.xml (and, for FMI 3, sources/buildDescription.xml) and the C
header config.h from fmu/variables.py through templates/fmu/; gather the sources (the
generated kinematics and planner C, the FMU core, the FMI wrapper, the model); write the shipped
path programs into resources/ in the one form the controller reads (PathProgram.resource_text);
compile the Linux binary; zip with fixed dates and order. The instantiation token (GUID) is a
hash of everything else in the FMU, so a rebuild of the same inputs gives the same bytes and any
change gives a new token.
"""
from __future__ import annotations

import hashlib
import math
import re
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from gantrytau.codegen.literals import float_literal
from gantrytau.codegen.templating import environment
from gantrytau.core import resources
from gantrytau.core.compiler import CFLAGS as LIBRARY_FLAGS, c_compiler, run_compiler
from gantrytau.core.errors import UserError
from gantrytau.core.files import write_atomically
from gantrytau.machine.machine import KERNELS_HEADERS, RUNTIME_INCLUDES, Machine, default_machine
from gantrytau.path.program import PATHS, load_path_program

from gantrytau.fmu.variables import (EXTRA_UNITS, UNITS, Model, Variable, controller_model, dynamic_plant_model,
                                     home_actuators, plant_model)

FMU_C = resources.folder("fmu") / "c"
BUILD = Path("build") / "fmu"   # `make fmu`, in the repository
SHIPPED_PATHS = ("short_path", "long_path")
BINARY_DIR = {2: "linux64", 3: "x86_64-linux"}
WRAPPER = {2: "fmi2_wrapper.c", 3: "fmi3_wrapper.c"}
# the library's flags (runtime/c/cflags.txt: the FMU's kinematics are the library's, bit for bit),
# and the FMU binary's own
CFLAGS = (*LIBRARY_FLAGS, "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wextra", "-Werror")
ZIP_DATE = (1980, 1, 1, 0, 0, 0)
TOKEN_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"

# SI base-unit exponents of the units the variables use
BASE_UNITS = {"1/s": (("s", -1),), "m": (("m", 1),), "m/s": (("m", 1), ("s", -1)), "rad": (("rad", 1),),
              "rad/s": (("rad", 1), ("s", -1)), "s": (("s", 1),),
              "N.m": (("kg", 1), ("m", 2), ("s", -2)), "N.m.s/rad": (("kg", 1), ("m", 2), ("s", -1), ("rad", -1)),
              "N.m/rad": (("kg", 1), ("m", 2), ("s", -2), ("rad", -1))}
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
# FMI 3: each unit once, as a Float64Type the variables refer to by declaredType (as the
# Reference-FMUs do; fmi-sim refuses a unit attribute on the variable itself)
DECLARED_TYPES = {"1/s": "Frequency", "m": "Length", "m/s": "Speed", "rad": "Angle", "rad/s": "AngularVelocity",
                  "s": "Time", "N.m": "Torque", "N.m.s/rad": "TorquePerAngularVelocity", "N.m/rad": "TorquePerAngle"}


def fmi_headers() -> Path:
    """The FMI 2.0.4 and 3.0 standard headers (BSD-2-Clause, as the Modelica Association
    publishes them; the same fmpy ships), kept in fmu/c/fmi so that the build needs no fmpy."""
    return FMU_C / "fmi"


def _xml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return float_literal(value)
    return str(value)


def _c_value(variable: Variable) -> str:
    if variable.type == "Real":
        return float_literal(variable.start)
    if variable.type == "Boolean":
        return "1" if variable.start else "0"
    return str(variable.start)


def _check_range(model: Model, v: Variable) -> None:
    """Every Real and Integer parameter and input has a finite range holding its start value;
    nothing else has one (the core checks each value set against it)."""
    ranged = v.type in ("Real", "Integer") and v.causality in ("parameter", "input")
    where = f"{model.name}: {v.name}"
    if not ranged:
        if v.min is not None or v.max is not None:
            raise ValueError(f"{where}: only Real and Integer parameters and inputs have a range")
        return
    if v.min is None or v.max is None:
        raise ValueError(f"{where}: a {v.causality} needs a range (min and max)")
    if not (math.isfinite(v.min) and math.isfinite(v.max) and v.min <= v.max):
        raise ValueError(f"{where}: the range [{v.min}, {v.max}] must be finite and not empty")
    if v.type == "Integer" and not (isinstance(v.min, int) and isinstance(v.max, int)):
        raise ValueError(f"{where}: an Integer's range must be integers")
    if not v.min <= v.start <= v.max:
        raise ValueError(f"{where}: the start value {v.start} is outside the range [{v.min}, {v.max}]")


def _c_bound(value) -> str:
    return "0.0" if value is None else float_literal(float(value))


def _variable_context(model: Model):
    counts = {"Real": 0, "Integer": 0, "Boolean": 0, "String": 0}
    rows, macros, starts = [], [], {key: [] for key in counts}
    seen = set()
    for vr, v in enumerate(model.variables):
        _check_range(model, v)
        if v.causality == "independent":
            index = -1
        else:
            index = counts[v.type]
            counts[v.type] += 1
            starts[v.type].append("0" if v.start is None and v.type != "String" else
                                  (_c_value(v) if v.type != "String" else v.start))
            base = v.name.split("[")[0]
            if base not in seen:
                seen.add(base)
                macros.append({"name": f"FMU_{v.type.upper()}_{base}", "index": index})
        initial = None
        if v.causality == "parameter":
            initial = "exact"
        elif v.causality == "output":
            initial = "calculated"
        rows.append({
            "name": v.name, "vr": vr, "type": v.type, "type3": FMI3_TYPES[v.type], "index": index,
            "causality": v.causality, "variability": v.variability, "description": v.description,
            "c_causality": {"parameter": "PARAMETER", "input": "INPUT", "output": "OUTPUT",
                            "independent": "OUTPUT"}[v.causality],
            "start": v.start, "start_xml": None if v.start is None else _xml(v.start), "unit": v.unit,
            "initial": initial, "initial3": "calculated" if v.causality == "output" else None,
            "min_xml": None if v.min is None else _xml(v.min), "max_xml": None if v.max is None else _xml(v.max),
            "bounded": int(v.min is not None), "c_min": _c_bound(v.min), "c_max": _c_bound(v.max),
            "c_unit": v.unit or "", "declared_type": DECLARED_TYPES[v.unit] if v.unit else None,
        })
    # config.h's variability enum has no "independent"-specific value: time is continuous
    by_name = {v.name: (vr, v) for vr, v in enumerate(model.variables)}
    outputs = []
    for vr, v in enumerate(model.variables):
        if v.causality != "output":
            continue
        for name in v.initial_dependencies:  # each must be an input or a parameter (initial exact)
            if name not in by_name or by_name[name][1].causality not in ("input", "parameter"):
                raise ValueError(f"{model.name}: {v.name} depends on {name!r}, not an input or parameter of it")
        depends = sorted(by_name[name][0] for name in v.initial_dependencies)
        outputs.append({"index": vr + 1, "vr": vr, "initial_indices": " ".join(str(d + 1) for d in depends),
                        "initial_vrs": " ".join(str(d) for d in depends)})
    # every model's description defines UNITS (as it always has), and the extra ones its variables use
    units = (*UNITS, *(u for u in EXTRA_UNITS if any(v.unit == u for v in model.variables)))
    return {
        "variables": rows, "counts": counts, "macros": macros, "starts": starts, "outputs": outputs,
        "units": [{"name": u, "base": BASE_UNITS[u]} for u in units],
        "declared_types": [{"name": DECLARED_TYPES[u], "unit": u} for u in units],
    }


# the machine's C an FMU compiles in: kinematics (with the parts gantrytau.c includes) and planner,
# not the batch functions and their threads
FMU_KINEMATICS = ("gantrytau.c", "gantrytau_path.c", *RUNTIME_INCLUDES, "gantrytau.h", "gantrytau_path.h",
                  *KERNELS_HEADERS)


def _sources(model: Model, fmi: int, machine: Machine) -> dict[str, bytes]:
    files = {path.name: path.read_bytes() for path in (*machine.c_sources, *machine.c_headers)
             if path.name in FMU_KINEMATICS}
    for name in ("fmu_core.c", "fmu_core.h", "drive_train.h", WRAPPER[fmi], f"{model.c_source}.c",
                 f"{model.state_header}.h"):
        files[name] = (FMU_C / name).read_bytes()
    if model.constants:
        files[f"{model.c_source}_data.h"] = _constants_header(model).encode()
    return files


def _constants_header(model: Model) -> str:
    """<c_source>_data.h: the values the model builds in (the machine's masses and drive train), as
    static const arrays (read only: no mutable state)."""
    guard = f"FMU_{model.c_source.upper()}_DATA_H"
    lines = [f"/* Generated by fmu/build.py from the machine's mass model and drive train "
             f"(gantrytau/fmu/variables.py); do not edit by hand. */",
             f"#ifndef {guard}", f"#define {guard}", ""]
    for name, values in model.constants:
        literals = ", ".join(float_literal(float(v)) for v in values)
        if len(values) == 1:
            lines.append(f"#define DP_{name} {literals}")
        else:
            lines.append(f"static const double DP_{name}[{len(values)}] = {{ {literals} }};")
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def _token(parts: dict[str, bytes]) -> str:
    digest = hashlib.sha256()
    for name in sorted(parts):
        digest.update(name.encode() + b"\0" + parts[name] + b"\0")
    h = digest.hexdigest()
    return f"{{{h[0:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"


def _path_programs(program: UserPath | None) -> dict[str, str]:
    """The controller's path programs: resource name -> resource text (the shipped ones, and the user's)."""
    texts = {name: load_path_program(PATHS / f"{name}.toml").resource_text() for name in SHIPPED_PATHS}
    if program is not None:
        texts[program.name] = program.program.resource_text()
    return texts


def render_fmu(model: Model, fmi: int, machine: Machine | None = None,
               program: UserPath | None = None) -> dict[str, bytes]:
    """Every file of the FMU but the binary: archive path -> bytes."""
    env = environment()
    context = _variable_context(model)
    sources = _sources(model, fmi, default_machine() if machine is None else machine)
    source_names = sorted(n for n in sources if n.endswith(".c"))

    def render(token: str) -> dict[str, bytes]:
        common = dict(context, model=model, token=token, sources=source_names,
                      path_programs=", ".join(_path_programs(program)) if model.name == "GantryTauController" else "",
                      preamble_text="Generated by fmu/build.py from fmu/variables.py; do not edit by hand.")
        files = {f"sources/{name}": data for name, data in sources.items()}
        files["sources/config.h"] = env.get_template("fmu/config.h.jinja").render(
            preamble="/* Generated by fmu/build.py from fmu/variables.py; do not edit by hand. */",
            **common).encode()
        files["modelDescription.xml"] = env.get_template(f"fmu/modelDescription{fmi}.xml.jinja").render(
            **common).encode()
        if fmi == 3:
            files["sources/buildDescription.xml"] = env.get_template("fmu/buildDescription.xml.jinja").render(
                **common).encode()
        if model.name == "GantryTauController":
            for name, text in _path_programs(program).items():
                files[f"resources/{name}.path"] = text.encode()
        return files

    token = _token(render(TOKEN_PLACEHOLDER))
    return render(token)


# The kinematics and the planner are the same C in every FMU of a machine (the same sources and
# flags give the same object, byte for byte), and they are most of its compile time: a build of
# the four FMUs compiles them once and links the object into each.
SHARED_UNITS = ("gantrytau.c", "gantrytau_path.c")


class SharedObjects:
    """The object files of SHARED_UNITS, compiled on first use into `folder`, each keyed by the
    compiler, the flags and every kinematics file it may include (a changed input compiles anew)."""

    def __init__(self, folder: Path):
        self.folder = folder
        self._built: dict[str, Path] = {}

    def object_file(self, name: str, files: dict[str, bytes], sources: Path) -> Path:
        digest = hashlib.sha256(repr((c_compiler(), CFLAGS, name)).encode())
        for part in sorted(n for n in files if n.startswith("sources/") and n[len("sources/"):] in FMU_KINEMATICS):
            digest.update(part.encode() + b"\0" + files[part] + b"\0")
        key = digest.hexdigest()[:16]
        if key not in self._built:
            target = self.folder / f"{Path(name).stem}-{key}.o"
            flags = [f for f in CFLAGS if f != "-shared"]
            result = run_compiler([*flags, "-c", "-I", str(sources), str(sources / name), "-o", str(target)],
                                  f"compiling {name} for the FMUs", cwd=self.folder)
            if result.returncode != 0:
                raise RuntimeError(f"compiling {name} for the FMUs failed:\n{' '.join(result.args)}\n{result.stderr}")
            self._built[key] = target
        return self._built[key]


def compile_binary(model: Model, fmi: int, files: dict[str, bytes], work: Path,
                   shared: SharedObjects | None = None) -> bytes:
    """The shared library, compiled from the FMU's own sources/ (with `shared`, the kinematics
    and planner linked from its objects instead of compiled again)."""
    sources = work / "sources"
    sources.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        if name.startswith("sources/"):
            (sources / name[len("sources/"):]).write_bytes(data)
    output = work / f"{model.name}.so"
    units = [shared.object_file(p.name, files, sources) if shared is not None and p.name in SHARED_UNITS else p
             for p in sorted(sources.glob("*.c"))]
    arguments = [*CFLAGS, "-I", str(sources), "-I", str(fmi_headers()), *map(str, units), "-lm", "-o", str(output)]
    result = run_compiler(arguments, f"building the {model.name} FMU", cwd=work)
    if result.returncode != 0:
        raise RuntimeError(f"compiling {model.name} (FMI {fmi}) failed:\n{' '.join(result.args)}\n{result.stderr}")
    return output.read_bytes()


def write_zip(files: dict[str, bytes], target: Path) -> None:
    """Entries sorted, fixed dates and permissions: the same files give the same bytes."""

    def write(handle) -> None:
        with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name in sorted(files):
                info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                archive.writestr(info, files[name])

    write_atomically(target, write, text=False, make_folder=True)


@dataclass(frozen=True)
class UserPath:
    """A path program of the user's to build into the controller: its resource name (the `path`
    parameter's default), the program, and its length (the default experiment's stop time)."""
    name: str
    program: object  # gantrytau.path_program.PathProgram
    total_time: float


RESOURCE_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")


def user_path(file: str | Path, machine: Machine | None = None) -> UserPath:
    """The path program in `file`, planned on the machine's C library to find its length; its
    resource name is the file's stem (letters, digits, _ and - only)."""
    from gantrytau.kinematics.backends import c_library
    from gantrytau.path.c_planner import CTrajectory

    name = Path(file).stem
    if not RESOURCE_NAME.fullmatch(name):
        raise UserError(f"{file}: the FMU names a path program by its file's stem, which may hold only letters, "
                        f"digits, _ and - (at most 64): rename the file")
    program = load_path_program(file)
    library = None if machine is None else c_library(machine)
    return UserPath(name, program, CTrajectory(program, tstep=0.001, library=library).total_time)


def models(machine: Machine, program: UserPath | None = None) -> list[Model]:
    """The controller, the plant and the dynamic plant of a machine: its drive train (and mass model:
    the dynamic plant, where it has one), starting at its home pose; with a user's path program,
    the controller runs it by default, and all stop at its end."""
    home = home_actuators(machine)
    if program is None:
        found = [controller_model(machine.drive_train, home), plant_model(machine.drive_train, home),
                 dynamic_plant_model(machine, home)]
    else:
        found = [controller_model(machine.drive_train, home, program.name, program.total_time),
                 plant_model(machine.drive_train, home, program.total_time),
                 dynamic_plant_model(machine, home, program.total_time)]
    # the dynamic plant needs the machine's mass model and drive dynamics: without them, the four
    return [model for model in found if model is not None]


def fmu_path(model_name: str, fmi: int, folder: Path = BUILD) -> Path:
    return folder / f"{model_name}-fmi{fmi}.fmu"


def _current(target: Path, files: dict[str, bytes]) -> bool:
    """The FMU at target was built from exactly these files (its model description matches)."""
    try:
        with zipfile.ZipFile(target) as archive:
            return archive.read("modelDescription.xml") == files["modelDescription.xml"]
    except (OSError, KeyError, zipfile.BadZipFile):
        return False


def build_all(folder: Path = BUILD, versions=(2, 3), only_if_stale: bool = False,
              machine: Machine | None = None, program: UserPath | None = None) -> list[Path]:
    """Build every FMU of a machine (default: the package's own, from the geometry its C was
    generated from); with only_if_stale, keep those whose inputs have not changed (the token
    in the model description is a hash of all of them)."""
    machine = default_machine() if machine is None else machine
    written = []
    with tempfile.TemporaryDirectory() as objects:
        shared = SharedObjects(Path(objects))
        for model in models(machine, program):
            for fmi in versions:
                files = render_fmu(model, fmi, machine, program)
                if only_if_stale and _current(fmu_path(model.name, fmi, folder), files):
                    written.append(fmu_path(model.name, fmi, folder))
                    continue
                with tempfile.TemporaryDirectory() as work:
                    binary = compile_binary(model, fmi, files, Path(work), shared)
                files[f"binaries/{BINARY_DIR[fmi]}/{model.name}.so"] = binary
                target = fmu_path(model.name, fmi, folder)
                write_zip(files, target)
                written.append(target)
    return written


def fmus_for(machine: Machine | None = None, versions=(2, 3)) -> Path:
    """The folder holding the machine's FMUs of these FMI versions, built from what is at hand:
    a machine folder's own; for the default machine the packaged ones when they were built from
    the very files at hand (their tokens match), else ones built into the cache (needs a C
    compiler: a checkout whose sources changed)."""
    machine = default_machine() if machine is None else machine
    if machine.fmu_folder is not None:
        return machine.fmu_folder
    packaged = resources.prebuilt() / "fmu"
    if all(_current(fmu_path(model.name, fmi, packaged), render_fmu(model, fmi, machine))
           for model in models(machine) for fmi in versions):
        return packaged
    cache = resources.cache_folder("fmu")
    build_all(cache, versions, only_if_stale=True, machine=machine)
    return cache

