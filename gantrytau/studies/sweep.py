"""`gantrytau sweep`: a design study. Many geometries, each made into its own machine, each
machine's workspace measured, on a Dask cluster.

A sweep file (examples/sweep_example.toml documents every key) names a base geometry (default
the packaged one), the parameters to vary (each a dotted path into the geometry's TOML data,
"links.A.length", "links.D.base_offset[1]", "limits.actuators.q1[1]"), a design (`grid`: every
combination of the listed values, the first parameter slowest; `random`: `samples` points
drawn uniformly from each parameter's range with numpy's generator seeded by `seed`, rounded to
`round` decimals so that the geometry stays a short decimal, exact in the symbolic model), and
the workspace to measure (`gantrytau.studies.workspace`: alpha, gamma, resolution, bounds, mode).

Each design point is the base geometry's TOML data with the parameters set. It is checked as
`gantrytau regenerate` checks a geometry: `geometry_from_dict` (each value) and
`geometry_check.check_geometry_model` (the model: joints, reach, the home pose and its
conditioning). A design that fails is a row with its reason, not an error. A design that passes
is written to a file, made into a machine folder by `machine_folder.generate_machine` (derived,
rendered, compiled), and its workspace is evaluated there through the C batch functions.

Why regenerate and compile each design rather than one kernel taking the geometry as inputs:
the generated kernels fold the geometry's exact values into one CSE per kernel, and the solvers,
limits and checks are verified for that code. A parametric kernel would be a second derivation,
a second ABI and a second set of checks to keep in step with the first, and its answers would
not be those of the machine the design would ship as. Regenerating costs a fixed price per
design, a few seconds to check, derive, render and compile it (`generate_machine(...,
fmus=False)`: the four FMUs, which a sweep does not use, are not built), and the workspace a
second or less at the usual steps. A design study is tens to hundreds of designs: minutes on a laptop, less on a cluster, the designs independent
of each other and spread over the workers as they are.

Where it runs: a local Dask cluster (`distributed.LocalCluster`, `--workers` processes of one
thread each) by default; an existing cluster with `--scheduler tcp://HOST:PORT`; or, with
`--in-process`, the same work function in a plain loop without Dask. The work function,
`evaluate_design`, is importable at the top level and takes and returns plain data, so any
worker with gantrytau installed can run it, and it writes only into its own temporary folder.

Results in the output folder: `results.csv` (one row per design), `results.parquet` (where
pyarrow is installed), `sweep.png` (volume and worst condition per design), and
`designs/design_NNN.toml`, each design's geometry, to regenerate or inspect it.
"""
from __future__ import annotations

import copy
import io
import itertools
import json
import math
import os
import re
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from gantrytau.core.errors import UserError
from gantrytau.studies.sweep_results import write_results

DESIGN_KINDS = ("grid", "random")
MAX_DESIGNS = 10_000
DEFAULT_ROUND = 4                   # decimals of a random design's values (0.1 mm, 0.1 mrad)
_TOP_KEYS = {"base_geometry", "design", "parameter", "workspace"}
_DESIGN_KEYS = {"kind", "samples", "seed", "round"}
_PARAMETER_KEYS = {"path", "values", "range"}
_WORKSPACE_KEYS = {"alpha", "gamma", "resolution", "bounds", "mode"}
_PATH_PART = re.compile(r"([A-Za-z0-9_-]+)((?:\[\d+\])*)")
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
RESULT_COLUMNS = ("design", "status", "reason", "volume_m3", "worst_condition", "condition_p95",
                  "smallest_margin_m", "xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "points", "reachable_points",
                  "geometry_hash", "generate_seconds", "evaluate_seconds", "seconds")


# ---------------------------------------------------------------- the sweep file


@dataclass(frozen=True)
class Parameter:
    path: str
    keys: tuple                      # the path as dict keys (str) and list indices (int)
    values: tuple | None = None      # grid
    range: tuple[float, float] | None = None   # random


@dataclass(frozen=True)
class Sweep:
    base_geometry: Path
    base_data: dict
    kind: str
    parameters: tuple[Parameter, ...]
    samples: int
    seed: int
    round: int
    workspace: dict                  # keyword arguments of workspace settings (plain data)


def parse_key_path(path: str) -> tuple:
    """"links.D.base_offset[1]" as ("links", "D", "base_offset", 1)."""
    keys = []
    for part in str(path).split("."):
        match = _PATH_PART.fullmatch(part)
        if not match:
            raise UserError(f"parameter path {path!r}: {part!r} is not a key or key[index] "
                            "(e.g. links.D.base_offset[1])")
        keys.append(match.group(1))
        keys += [int(i) for i in re.findall(r"\[(\d+)\]", match.group(2))]
    return tuple(keys)


def value_at(data, keys: tuple, path: str):
    """The value at keys in data, or a UserError naming what is missing."""
    value = data
    for depth, key in enumerate(keys):
        where = _shown_path(keys[:depth + 1])
        if isinstance(key, int):
            if not isinstance(value, list) or key >= len(value):
                raise UserError(f"parameter {path}: {where} is not in the base geometry (no such list item)")
        elif not isinstance(value, dict) or key not in value:
            raise UserError(f"parameter {path}: {where} is not in the base geometry")
        value = value[key]
    return value


def with_values(data: dict, values: dict[tuple, object]) -> dict:
    """A copy of data with each keys -> value set."""
    out = copy.deepcopy(data)
    for keys, value in values.items():
        parent = out
        for key in keys[:-1]:
            parent = parent[key]
        parent[keys[-1]] = value
    return out


def _shown_path(keys) -> str:
    text = ""
    for key in keys:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else key)
    return text


def _table(value, field: str, allowed: set) -> dict:
    if not isinstance(value, dict):
        raise UserError(f"{field}: expected a table")
    unknown = sorted(set(value) - allowed)
    if unknown:
        raise UserError(f"{field}.{unknown[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")
    return value


def _whole(value, field: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise UserError(f"{field}: expected a whole number from {low} to {high}, got {value!r}")
    return value


def _number(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"{field}: expected a finite number, got {value!r}")
    return float(value)


def _parameter(table, index: int, kind: str, base_data: dict) -> Parameter:
    field = f"parameter[{index}]"
    table = _table(table, field, _PARAMETER_KEYS)
    if not isinstance(table.get("path"), str):
        raise UserError(f"{field}.path: missing (a dotted key into the geometry, e.g. \"links.A.length\")")
    path = table["path"]
    keys = parse_key_path(path)
    value_at(base_data, keys, path)
    if kind == "grid":
        values = table.get("values")
        if "range" in table or not isinstance(values, list) or not values:
            raise UserError(f"{field} ({path}): a grid design lists `values = [...]` (at least one), not a range")
        return Parameter(path, keys, values=tuple(values))
    pair = table.get("range")
    if "values" in table or not isinstance(pair, list) or len(pair) != 2:
        raise UserError(f"{field} ({path}): a random design gives `range = [lo, hi]`, not values")
    low, high = (_number(v, f"{field}.range[{i}]") for i, v in enumerate(pair))
    if not low < high:
        raise UserError(f"{field}.range: lo ({low}) must be below hi ({high})")
    return Parameter(path, keys, range=(low, high))


def _workspace_settings(table) -> dict:
    from gantrytau.studies.workspace import DEFAULT_RESOLUTION, checked_bounds, orientation_values

    table = _table(table if table is not None else {}, "workspace", _WORKSPACE_KEYS)
    settings = {"alpha": str(table.get("alpha", "0")), "gamma": str(table.get("gamma", "0")),
                "resolution": _number(table.get("resolution", DEFAULT_RESOLUTION), "workspace.resolution"),
                "mode": str(table.get("mode", "000")), "bounds": None}
    orientation_values(settings["alpha"], "alpha")  # refused here, before any design is made
    orientation_values(settings["gamma"], "gamma")
    if "bounds" in table:
        bounds = table["bounds"]
        if not isinstance(bounds, list):
            raise UserError("workspace.bounds: expected [xmin, xmax, ymin, ymax, zmin, zmax] (m)")
        settings["bounds"] = [list(p) for p in checked_bounds([_number(v, "workspace.bounds") for v in bounds])]
    return settings


def load_sweep(path) -> Sweep:
    """The sweep file at path, checked; a UserError naming the key at fault."""
    from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, GeometryError
    from gantrytau.core.toml_files import read_toml

    path = Path(path)
    data = _table(read_toml(path, UserError, "sweep file"), str(path), _TOP_KEYS)
    base = Path(data.get("base_geometry", DEFAULT_GEOMETRY_FILE))
    base = base if base.is_absolute() else path.parent / base
    base_data = read_toml(base, GeometryError, "geometry file")
    design = _table(data.get("design", {"kind": "grid"}), "design", _DESIGN_KEYS)
    kind = design.get("kind", "grid")
    if kind not in DESIGN_KINDS:
        raise UserError(f"design.kind: {kind!r}: expected one of {', '.join(DESIGN_KINDS)}")
    tables = data.get("parameter")
    if not isinstance(tables, list) or not tables:
        raise UserError("parameter: missing: give at least one [[parameter]] with a path")
    parameters = tuple(_parameter(t, i, kind, base_data) for i, t in enumerate(tables))
    if len({p.path for p in parameters}) != len(parameters):
        raise UserError("parameter: a path is listed twice")
    samples = _whole(design.get("samples", 1 if kind == "grid" else 0), "design.samples", 1, MAX_DESIGNS)
    sweep = Sweep(base_geometry=base, base_data=base_data, kind=kind, parameters=parameters, samples=samples,
                  seed=_whole(design.get("seed", 0), "design.seed", 0, 2**63 - 1),
                  round=_whole(design.get("round", DEFAULT_ROUND), "design.round", 0, 12),
                  workspace=_workspace_settings(data.get("workspace")))
    count = math.prod(len(p.values) for p in parameters) if kind == "grid" else samples
    if count > MAX_DESIGNS:
        raise UserError(f"the design has {count:,} points, more than {MAX_DESIGNS:,}")
    return sweep


def design_points(sweep: Sweep) -> list[dict[str, object]]:
    """Every design's parameter values, {path: value}, in order."""
    if sweep.kind == "grid":
        return [dict(zip((p.path for p in sweep.parameters), combination))
                for combination in itertools.product(*(p.values for p in sweep.parameters))]
    import numpy as np

    rng = np.random.default_rng(sweep.seed)
    draws = rng.uniform([p.range[0] for p in sweep.parameters], [p.range[1] for p in sweep.parameters],
                        size=(sweep.samples, len(sweep.parameters)))
    return [{p.path: round(float(v), sweep.round) for p, v in zip(sweep.parameters, row)} for row in draws]


# ---------------------------------------------------------------- TOML out


def toml_text(data: dict) -> str:
    """TOML for a table of tables, lists, strings, booleans and numbers (a geometry's data): each
    value as tomllib reads it back."""
    out = io.StringIO()
    _write_table(out, data, ())
    return out.getvalue()


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else json.dumps(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)     # the shortest decimal that reads back as the same number
    if isinstance(value, str):
        return json.dumps(value)   # JSON's escapes are TOML's
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise UserError(f"cannot write {value!r} to TOML")


def _write_table(out, table: dict, prefix: tuple) -> None:
    plain = {k: v for k, v in table.items() if not isinstance(v, dict)}
    if prefix and (plain or not table):
        out.write("\n[" + ".".join(_toml_key(k) for k in prefix) + "]\n")
    for key, value in plain.items():
        out.write(f"{_toml_key(key)} = {_toml_value(value)}\n")
    for key, value in table.items():
        if isinstance(value, dict):
            _write_table(out, value, (*prefix, key))


# ---------------------------------------------------------------- one design (runs on a worker)


def evaluate_design(task: dict) -> dict:
    """One design: task {"design": index, "name": file stem, "geometry": TOML data, "workspace":
    settings, "threads": int or None, "machine_folder": where to keep it, or None}; the result
    row as plain data (RESULT_COLUMNS; status "ok" or "failed" with the reason)."""
    started = time.perf_counter()
    row = {"design": task["design"], "status": "failed", "reason": ""}
    try:
        geometry = _checked_geometry(task["geometry"], task["name"])
        row["geometry_hash"] = geometry.content_hash()
        with tempfile.TemporaryDirectory(prefix="gantrytau-sweep-") as work:
            folder = Path(task["machine_folder"] or Path(work) / "machine")
            generating = time.perf_counter()
            _generate(task["geometry"], task["name"], Path(work), folder)
            evaluating = time.perf_counter()
            row.update(_workspace_figures(folder, task["workspace"], task.get("threads")))
            row["generate_seconds"] = round(evaluating - generating, 3)
            row["evaluate_seconds"] = round(time.perf_counter() - evaluating, 3)
        row["status"] = "ok"
    except UserError as error:     # the design's fault; anything else is a bug and stops the sweep
        row["reason"] = str(error)
    row["seconds"] = round(time.perf_counter() - started, 3)
    return row


def _checked_geometry(data: dict, name: str):
    from gantrytau.model.geometry import geometry_from_dict
    from gantrytau.derive.geometry_check import check_geometry_model

    geometry = geometry_from_dict(data, source_file=f"{name}.toml")
    check_geometry_model(geometry)
    return geometry


def _generate(data: dict, name: str, work: Path, folder: Path) -> None:
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
    from gantrytau.machine.generate import generate_machine

    geometry_file = work / f"{name}.toml"
    geometry_file.write_text(toml_text(data), encoding="utf-8")
    generate_machine(geometry_file, folder, DEFAULT_DRIVE_TRAIN_FILE, fmus=False)  # the kinematics alone


def _workspace_figures(folder: Path, settings: dict, threads) -> dict:
    from gantrytau.kinematics.api import Kinematics
    from gantrytau.studies.workspace import evaluate_workspace, orientation_values

    result = evaluate_workspace(Kinematics("c", machine=folder), orientation_values(settings["alpha"], "alpha"),
                                orientation_values(settings["gamma"], "gamma"), settings["resolution"],
                                settings["bounds"], settings["mode"], threads)
    summary = result.summary()
    bounds = summary["bounds"] or [[None, None]] * 3
    return {"volume_m3": summary["volume_m3"], "worst_condition": summary["worst_condition"],
            "condition_p95": summary["condition_p95"],
            "smallest_margin_m": summary["smallest_margin_m"], "points": summary["points"],
            "reachable_points": summary["reachable_points"],
            **{f"{axis}{end}": bounds[i][j] for i, axis in enumerate("xyz") for j, end in enumerate(("min", "max"))}}


# ---------------------------------------------------------------- the whole sweep


def design_tasks(sweep: Sweep, threads: int | None, machines: Path | None) -> tuple[list[dict], list[dict]]:
    """(each design's parameter values, each design's task for evaluate_design)."""
    points = design_points(sweep)
    keys = {p.path: p.keys for p in sweep.parameters}
    tasks = []
    for index, values in enumerate(points):
        name = f"design_{index:03d}"
        tasks.append({"design": index, "name": name, "workspace": sweep.workspace, "threads": threads,
                      "geometry": with_values(sweep.base_data, {keys[path]: v for path, v in values.items()}),
                      "machine_folder": None if machines is None else str(machines / name)})
    return points, tasks


def _in_process(tasks, quiet: bool) -> list[dict]:
    rows = []
    for task in tasks:
        rows.append(evaluate_design(task))
        _report(len(rows), len(tasks), rows[-1], quiet)
    return rows


def _require_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise UserError("the sweep runs on Dask, which is not installed: pip install 'gantrytau[sweep]' "
                        "(dask, distributed, pyarrow), or run it without Dask with --in-process") from None


def _dask_client(scheduler: str | None, workers: int):
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as error:
            raise UserError(f"--scheduler {scheduler}: cannot connect ({error})") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _on_dask(tasks, scheduler: str | None, workers: int, quiet: bool) -> list[dict]:
    from distributed import as_completed

    client, cluster = _dask_client(scheduler, workers)
    try:
        futures = client.map(evaluate_design, tasks, pure=False)
        for done, future in enumerate(as_completed(futures), start=1):
            _report(done, len(tasks), future.result(), quiet)
        return [future.result() for future in futures]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _report(done: int, total: int, row: dict, quiet: bool) -> None:
    if quiet:
        return
    what = (f"{row['volume_m3']:.4f} m^3" if row["status"] == "ok" else f"failed: {row['reason']}")
    print(f"sweep: {done}/{total} design {row['design']}: {what} ({row['seconds']:.1f} s)", file=sys.stderr)


def run_sweep(sweep: Sweep, out, *, scheduler: str | None = None, in_process: bool = False,
              workers: int | None = None, threads: int | None = None, keep_machines: bool = False,
              quiet: bool = True) -> list[dict]:
    """Evaluate every design of sweep and write the results into out; the rows (parameter values
    first, then RESULT_COLUMNS)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: not a folder")
    if not in_process:
        _require_dask()   # before anything is written
    cores = os.cpu_count() or 1
    workers = workers or cores
    threads = threads or max(1, cores // (1 if in_process else workers))
    points, tasks = design_tasks(sweep, threads, (out / "machines").resolve() if keep_machines else None)
    (out / "designs").mkdir(parents=True, exist_ok=True)
    for task in tasks:
        (out / "designs" / f"{task['name']}.toml").write_text(toml_text(task["geometry"]), encoding="utf-8")
    results = _in_process(tasks, quiet) if in_process else _on_dask(tasks, scheduler, workers, quiet)
    rows = [{**{path: _cell(v) for path, v in values.items()}, **{c: result.get(c) for c in RESULT_COLUMNS}}
            for values, result in zip(points, results)]
    write_results(rows, [p.path for p in sweep.parameters], RESULT_COLUMNS, out)
    return rows


def _cell(value):
    """A parameter value as a table cell: a number or text as it is, a list or table as JSON."""
    return json.dumps(value) if isinstance(value, (list, dict)) else value
