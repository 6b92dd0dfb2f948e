"""A design sweep's results: the table (results.csv, and results.parquet with pyarrow) and its
plot (sweep.png), one row per design, the parameters first."""
from __future__ import annotations

import csv
import io
from pathlib import Path

from gantrytau.core.files import write_atomically

MAX_GROUPS = 8   # a second parameter with at most this many values gets a series per value


def write_results(rows: list[dict], parameter_columns: list[str], result_columns, out: Path) -> list[Path]:
    """results.csv, results.parquet (with pyarrow) and sweep.png in out; the paths written."""
    columns = [*parameter_columns, *result_columns]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows({c: ("" if row.get(c) is None else row[c]) for c in columns} for row in rows)
    written = [write_atomically(out / "results.csv", text.getvalue())]
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        pyarrow = None
    if pyarrow is not None:
        table = pyarrow.table({c: _one_type([row.get(c) for row in rows]) for c in columns})
        written.append(write_atomically(out / "results.parquet",
                                        lambda handle: pyarrow.parquet.write_table(table, handle), text=False))
    written.append(out / "sweep.png")
    plot_sweep(rows, parameter_columns, out / "sweep.png")
    return written

def _one_type(values: list) -> list:
    """A column as Parquet takes it: of numbers, of text, or (mixed) all as text; None stays null."""
    kinds = {type(v) for v in values if v is not None}
    if kinds <= {int, float} or len(kinds) <= 1:
        return values
    return [None if v is None else str(v) for v in values]

def plot_sweep(rows: list[dict], parameter_columns: list[str], output) -> None:
    """Volume and worst condition number per design, against the first parameter where it is a
    number (else the design index), a series per value of the second parameter where it has few;
    failed designs marked at zero volume."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gantrytau.viz.plots import _save

    first = parameter_columns[0]
    numeric = all(isinstance(r[first], (int, float)) and not isinstance(r[first], bool) for r in rows)
    across = first if numeric else "design"
    failed = [r for r in rows if r["status"] != "ok"]
    figure, (volume, condition) = plt.subplots(1, 2, figsize=(13, 5))
    figure.suptitle(f"sweep: {len(rows)} designs, {len(failed)} failed")
    for label, group in _series([r for r in rows if r["status"] == "ok"], parameter_columns):
        volume.plot([r[across] for r in group], [r["volume_m3"] for r in group], "o-", label=label)
        conditioned = [r for r in group if r["worst_condition"] is not None]
        condition.plot([r[across] for r in conditioned], [r["worst_condition"] for r in conditioned], "o-",
                       label=label)
    if failed:  # a design that fails has no workspace
        volume.plot([r[across] for r in failed], [0.0] * len(failed), "x", color="red", label="failed")
    condition.set_yscale("log")
    volume.set(xlabel=across, ylabel="m^3", title="workspace volume")
    condition.set(xlabel=across, title="worst condition number of J5x5 in the workspace")
    for ax in (volume, condition):
        ax.legend(fontsize=8)
    _save(figure, [(volume, condition)], output)

def _series(rows: list[dict], parameter_columns: list[str]):
    """(label, rows) per value of the second parameter when it has at most MAX_GROUPS values, else one."""
    if len(parameter_columns) > 1:
        second = parameter_columns[1]
        values = list(dict.fromkeys(r[second] for r in rows))
        if len(values) <= MAX_GROUPS:
            return [(f"{second} = {v}", [r for r in rows if r[second] == v]) for v in values]
    return [("evaluated", rows)]
