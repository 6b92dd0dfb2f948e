"""gantrytau sweep: a local Dask cluster gives what the plain loop gives, a design that fails is
reported with its reason, the results' files, and the designs a sweep file makes."""
from __future__ import annotations

import csv
import sys
import tomllib

import pytest

from gantrytau.cli import main
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, geometry_from_dict, load_geometry
from gantrytau.studies.sweep import (RESULT_COLUMNS, design_points, load_sweep, parse_key_path, run_sweep,
                             toml_text)

# two designs that work and one whose link A cannot reach the home pose; the box is given, so
# the sweep does not depend on the default geometry's limits
GRID_SWEEP = f"""
base_geometry = "{DEFAULT_GEOMETRY_FILE.as_posix()}"
[design]
kind = "grid"
[[parameter]]
path = "links.A.length"
values = [1.25, 1.3, 0.2]
[workspace]
resolution = 0.1
bounds = [0.0, 2.4, 0.0, 1.4, 0.4, 1.6]
"""


def random_sweep(seed: int) -> str:
    return f"""
[design]
kind = "random"
samples = 5
seed = {seed}
round = 3
[[parameter]]
path = "links.A.length"
range = [1.2, 1.3]
[[parameter]]
path = "links.D.base_offset[1]"
range = [0.1, 0.15]
"""


def write(tmp_path, text: str, name: str = "sweep.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The grid sweep on a local Dask cluster of two workers, and in a plain loop."""
    folder = tmp_path_factory.mktemp("sweep")
    sweep = load_sweep(write(folder, GRID_SWEEP))
    on_dask = run_sweep(sweep, folder / "dask", workers=2, threads=1)
    in_process = run_sweep(sweep, folder / "loop", in_process=True, threads=1)
    return folder, on_dask, in_process


def test_dask_gives_the_same_figures_as_in_process(runs):
    _, on_dask, in_process = runs
    assert [r["status"] for r in on_dask] == [r["status"] for r in in_process] == ["ok", "ok", "failed"]
    for a, b in zip(on_dask, in_process):
        assert a["volume_m3"] == b["volume_m3"] and a["worst_condition"] == b["worst_condition"]
        assert a["geometry_hash"] == b["geometry_hash"]
    assert on_dask[0]["volume_m3"] > 0 and on_dask[0]["volume_m3"] != on_dask[1]["volume_m3"]


def test_a_design_that_fails_is_reported_with_its_reason(runs):
    _, on_dask, _ = runs
    failed = on_dask[2]
    assert failed["links.A.length"] == 0.2
    assert "link reach" in failed["reason"] and "links.A.length" in failed["reason"]
    assert failed["volume_m3"] is None


def test_results_files(runs):
    folder, on_dask, _ = runs
    with open(folder / "dask" / "results.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["links.A.length", *RESULT_COLUMNS]
    assert [float(r["volume_m3"]) for r in rows[:2]] == [r["volume_m3"] for r in on_dask[:2]]
    assert rows[2]["status"] == "failed" and rows[2]["volume_m3"] == ""
    pyarrow_parquet = pytest.importorskip("pyarrow.parquet")
    table = pyarrow_parquet.read_table(folder / "dask" / "results.parquet")
    assert table.column("volume_m3").to_pylist() == [r["volume_m3"] for r in on_dask]
    assert (folder / "dask" / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    design = load_geometry(folder / "dask" / "designs" / "design_001.toml")
    assert float(design.link("A").length) == 1.3 and design.content_hash() == on_dask[1]["geometry_hash"]


def test_random_design_is_reproducible(tmp_path):
    first = design_points(load_sweep(write(tmp_path, random_sweep(7))))
    again = design_points(load_sweep(write(tmp_path, random_sweep(7), "again.toml")))
    other = design_points(load_sweep(write(tmp_path, random_sweep(8), "other.toml")))
    assert first == again and first != other and len(first) == 5
    for point in first:
        assert 1.2 <= point["links.A.length"] <= 1.3 and 0.1 <= point["links.D.base_offset[1]"] <= 0.15
        assert round(point["links.A.length"], 3) == point["links.A.length"]


def test_geometry_written_back_is_the_same_geometry():
    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text(encoding="utf-8"))
    assert tomllib.loads(toml_text(data)) == data
    assert geometry_from_dict(tomllib.loads(toml_text(data))).content_hash() == load_geometry().content_hash()


def test_sweep_file_errors_are_named(tmp_path):
    assert parse_key_path("limits.actuators.q1[1]") == ("limits", "actuators", "q1", 1)
    with pytest.raises(UserError, match="links.Z"):
        load_sweep(write(tmp_path, GRID_SWEEP.replace("links.A.length", "links.Z.length")))
    with pytest.raises(UserError, match="range"):
        load_sweep(write(tmp_path, GRID_SWEEP.replace('kind = "grid"', 'kind = "random"\nsamples = 2')))
    with pytest.raises(UserError, match="design.kind"):
        load_sweep(write(tmp_path, GRID_SWEEP.replace('kind = "grid"', 'kind = "latin"')))


def test_without_dask_the_sweep_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)   # import distributed fails
    status = main(["sweep", str(write(tmp_path, GRID_SWEEP)), "--out", str(tmp_path / "out"), "--quiet"])
    assert status == 2 and "pip install 'gantrytau[sweep]'" in capsys.readouterr().err
