"""What a calibration writes: the calibrated geometry file, the JSON summary, the report and the
residual plot (docs/guides/calibration.md#outputs).

The geometry file is the nominal file with the identified values replaced (tomlkit keeps its
comments and layout), each replaced value's source "calibrated, sha256 <the measurements'>, <file>",
and a [tracks] table added when the nominal file had none. It is checked as any geometry is
(parsed, then the model checks) before anything is written.
"""
from __future__ import annotations

import io
import tomllib

import numpy as np
import tomlkit

from gantrytau.calibration.estimate import Calibration
from gantrytau.calibration.measurements import Measurements
from gantrytau.calibration.parameters import MACHINE, NAMES, TRACKER, UNITS, ErrorModel
from gantrytau.derive.geometry_check import check_geometry_model
from gantrytau.model.geometry import ACTUATORS, LINK_NAMES, TRACK_NAMES, Geometry, geometry_from_dict


def _changed(calibration: Calibration, prefix: str) -> bool:
    free = set(calibration.identifiability.free)
    return any(NAMES[i].startswith(prefix) for i in free)


def _floats(values) -> list[float]:
    return [float(v) for v in values]


def _set_source(table, key: str, note: str) -> None:
    source = table.get("source")
    if source is None:
        source = tomlkit.inline_table()
        table["source"] = source
    source[key] = note


def calibrated_geometry_text(calibration: Calibration, measurements: Measurements) -> str:
    """The calibrated geometry file's text, checked."""
    geometry = calibration.geometry
    # a source note is printable ASCII (the geometry's rule): the file's name made so, and short
    name = "".join(c if " " <= c <= "~" else "_" for c in measurements.source)[:100]
    note = f"calibrated, sha256 {measurements.sha256}, {name}"
    document = tomlkit.parse(geometry.source_text)
    theta = calibration.theta
    for k, name in enumerate(LINK_NAMES):
        table = document["links"][name]
        for key, start in (("platform_offset", 3 * k), ("base_offset", 18 + 3 * k)):
            if _changed(calibration, f"{name}.{key}."):
                table[key] = _floats(theta[start:start + 3])
                _set_source(table, key, note)
        if f"{name}.length" in MACHINE and _changed(calibration, f"{name}.length"):
            table["length"] = float(theta[MACHINE.index(f"{name}.length")])
            _set_source(table, "length", note)
    _write_tracks(document, calibration, note)
    header = (f"Calibrated by `gantrytau calibrate` from {measurements.source} (sha256 {measurements.sha256}): "
              f"{len(measurements.q)} measurements, RMS {calibration.rms_before * 1e6:.1f} um before, "
              f"{calibration.rms_after * 1e6:.1f} um after; the values whose source says \"calibrated\" were "
              f"estimated, every other value is {geometry.source_file}'s.")
    text = "".join(f"# {line}\n" for line in _wrap(header)) + "\n" + tomlkit.dumps(document)
    check_geometry_model(geometry_from_dict(tomllib.loads(text), "the calibrated geometry"))
    return text


def _write_tracks(document, calibration: Calibration, note: str) -> None:
    tilts, offsets = _changed(calibration, "track"), _changed(calibration, "q")
    if not (tilts or offsets):
        return
    error_model = ErrorModel(calibration.geometry)
    geometry = calibration.geometry
    if "tracks" not in document:
        tracks = tomlkit.table()
        tracks.add(tomlkit.comment("each track's direction (normalised on load) and each encoder's offset (m): "
                                   "Kb = base_offset + (q_cart + offset_cart) * direction_cart"))
        document.add("tracks", tracks)
    tracks = document["tracks"]
    directions = tomlkit.inline_table()
    for cart, name in enumerate(TRACK_NAMES, start=1):
        directions[name] = _floats(error_model.direction(calibration.theta, cart))
    encoder = tomlkit.inline_table()
    for j, name in enumerate(ACTUATORS, start=1):
        encoder[name] = float(calibration.theta[MACHINE.index(f"q{j}.encoder_offset")])
    old_sources = dict(geometry.tracks_source or ())
    tracks["direction"] = directions
    tracks["encoder_offset"] = encoder
    source = tomlkit.inline_table()
    source["direction"] = note if tilts else old_sources.get("direction", "assumed")
    source["encoder_offset"] = note if offsets else old_sources.get("encoder_offset", "assumed")
    tracks["source"] = source


def _wrap(text: str, width: int = 98) -> list[str]:
    import textwrap
    return textwrap.wrap(text, width, break_on_hyphens=False)


def parameter_table(calibration: Calibration) -> dict:
    free = set(calibration.identifiability.free)
    out = {}
    for i, name in enumerate(NAMES):
        out[name] = {"nominal": float(calibration.nominal[i]), "estimate": float(calibration.parameters[i]),
                     "sigma": float(calibration.sigma[i]), "unit": UNITS[name], "identified": i in free}
    return out


def summary(calibration: Calibration, measurements: Measurements, out: str | None) -> dict:
    """The JSON of `gantrytau calibrate --json`."""
    return {
        "tracker_frame": calibration.tracker_frame.tolist(),
        "rms_before_m": calibration.rms_before,
        "rms_after_m": calibration.rms_after,
        "unidentifiable": calibration.identifiability.fixed_names,
        "equivalents": {name: combination for name, combination in calibration.identifiability.equivalents},
        "measurements": len(measurements.q),
        "measurements_sha256": measurements.sha256,
        "outliers": [measurements.lines[i] for i in calibration.outliers],
        "noise_m": calibration.noise,
        "observability_index": calibration.observability,
        "max_residual_before_m": float(np.max(np.linalg.norm(calibration.residuals_before, axis=1))),
        "max_residual_after_m": float(np.max(np.linalg.norm(calibration.residuals_after, axis=1))),
        "parameters": parameter_table(calibration),
        "geometry": calibration.geometry.source_file,
        "out": out,
    }


def report_text(calibration: Calibration, measurements: Measurements, out: str | None) -> str:
    """The Markdown report: the figures, every parameter, what was fixed and why."""
    s = summary(calibration, measurements, out)
    lines = [f"# Calibration of {calibration.geometry.source_file}", "",
             f"- Measurements: {s['measurements']} from {measurements.source} (sha256 {measurements.sha256})",
             f"- RMS of the 3-D residuals: {s['rms_before_m'] * 1e6:.2f} um before (the nominal machine, "
             f"the best tracker frame), {s['rms_after_m'] * 1e6:.2f} um after",
             f"- Largest residual: {s['max_residual_before_m'] * 1e6:.2f} um before, "
             f"{s['max_residual_after_m'] * 1e6:.2f} um after",
             f"- Estimated tracker noise (one coordinate): {s['noise_m'] * 1e6:.2f} um",
             f"- Observability index O1 of the identified parameters: {s['observability_index']:.4g}",
             f"- Outliers (left out of the covariance): {', '.join(f'line {n}' for n in s['outliers']) or 'none'}",
             f"- Calibrated geometry: {out or '(not written)'}", "",
             "## Tracker frame (p_tracker = T p_machine)", "", "```text"]
    lines += ["  ".join(f"{v:+.9f}" for v in row) for row in calibration.tracker_frame]
    lines += ["```", "", "## Parameters", "",
              "| parameter | nominal | estimate | change | sigma | unit |", "|---|---|---|---|---|---|"]
    for name, row in s["parameters"].items():
        if name in TRACKER:
            continue
        if row["identified"]:
            lines.append(f"| {name} | {row['nominal']:.6f} | {row['estimate']:.6f} | "
                         f"{row['estimate'] - row['nominal']:+.6f} | {row['sigma']:.2e} | {row['unit']} |")
        else:
            lines.append(f"| {name} | {row['nominal']:.6f} | fixed | | | {row['unit']} |")
    lines += ["", "## Not identifiable, fixed at nominal", "",
              "Changing one of these moves every measurement as the listed changes of identified parameters "
              "(and of the tracker frame) do, so the data cannot tell them apart:", ""]
    for name, combination in s["equivalents"].items():
        terms = ", ".join(f"{v:+.3g} {n}" for n, v in list(combination.items())[:6])
        lines.append(f"- {name} ~ {terms}")
    return "\n".join(lines) + "\n"


def residual_plot(calibration: Calibration) -> bytes:
    """PNG: the residuals in XZ and YZ (as the seed's Figs 4.7 and 4.8), before and after,
    drawn as arrows at the measured points (machine frame), magnified to be seen."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    rotation = calibration.tracker_frame[:3, :3]
    points = calibration.poses_after[:, :3]
    figure = Figure(figsize=(11, 8.5))
    axes = figure.subplots(2, 2)
    largest = max(float(np.max(np.linalg.norm(calibration.residuals_before, axis=1))), 1e-12)
    gain = 0.1 / largest  # the largest "before" residual drawn 100 mm long
    for row, (residuals, when) in enumerate(((calibration.residuals_before, "before"),
                                             (calibration.residuals_after, "after"))):
        machine = residuals @ rotation          # back to the machine frame
        rms = float(np.sqrt(np.mean(np.sum(residuals ** 2, axis=1)))) * 1e6
        for column, (a, b, label) in enumerate(((0, 2, "XZ"), (1, 2, "YZ"))):
            ax = axes[row][column]
            ax.scatter(points[:, a], points[:, b], s=8, color="k")
            ax.quiver(points[:, a], points[:, b], machine[:, a] * gain, machine[:, b] * gain, angles="xy",
                      scale_units="xy", scale=1.0, color="tab:red" if row == 0 else "tab:blue", width=0.003)
            ax.set_title(f"{label}, {when} calibration (RMS {rms:.1f} um; arrows x{gain:.0f})")
            ax.set_xlabel(f"{'XY'[column]} (m)")
            ax.set_ylabel("Z (m)")
            ax.set_aspect("equal", adjustable="datalim")
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, metadata={"Software": None})
    return buffer.getvalue()


def geometry_of(text: str, name: str) -> Geometry:
    return geometry_from_dict(tomllib.loads(text), name)
