"""`gantrytau fmu --path FILE [--geometry FILE] --out DIR` (issue 13 part 4): the FMUs with a
user's path program built in, the controller's default, its length their default experiment."""
from __future__ import annotations

import contextlib
import io
import json
import shutil
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu

from gantrytau.cli import main
from gantrytau.path.program import PATHS

FMU_JSON: dict = {}  # what the fixture's `gantrytau fmu --json` printed


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("user_fmu")
    program = folder / "my_long.toml"
    shutil.copy(PATHS / "long_path.toml", program)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["fmu", "--path", str(program), "--out", str(folder / "out"), "--json"]) == 0
    FMU_JSON.update(json.loads(printed.getvalue()))
    return folder / "out"


def test_fmu_json_says_what_it_wrote(built):
    summary = FMU_JSON
    assert (summary["out"], summary["path"]) == (str(built), "my_long") and 99.0 < summary["total_time_s"] < 99.2
    names = [f"GantryTau{m}-fmi{v}.fmu" for m in ("Controller", "Plant", "DynamicPlant") for v in (2, 3)] + [
        "GantryTau.ssp"]
    assert sorted(Path(f).name for f in summary["wrote"]) == sorted(names)
    assert all(Path(f).parent == built for f in summary["wrote"])


@pytest.mark.parametrize("fmi", (2, 3))
def test_the_controller_runs_the_user_path_by_default(built, fmi):
    controller = built / f"GantryTauController-fmi{fmi}.fmu"
    description = read_model_description(str(controller))
    assert [v.start for v in description.modelVariables if v.name == "path"] == ["my_long"]
    stop = float(description.defaultExperiment.stopTime)
    assert 99.0 < stop < 99.2  # the long path's planned length, not the SHORT PATH's 85.1 s
    names = set(zipfile.ZipFile(controller).namelist())
    assert {"resources/my_long.path", "resources/short_path.path", "resources/long_path.path"} <= names
    plant = read_model_description(str(built / f"GantryTauPlant-fmi{fmi}.fmu"))
    assert float(plant.defaultExperiment.stopTime) == stop
    result = simulate_fmu(str(controller), step_size=0.001, output=["done", "status"])  # its default experiment
    assert result["done"][-1] and result["status"][-1] == 0 and abs(result["time"][-1] - stop) < 1e-9


def test_the_ssp_fits_the_user_path(built):
    import xml.etree.ElementTree as ET

    from fmpy.ssp.ssd import read_ssd

    read_ssd(str(built / "GantryTau.ssp"))  # valid against the SSP schema
    root = ET.fromstring(zipfile.ZipFile(built / "GantryTau.ssp").read("SystemStructure.ssd"))
    experiment = root.find("{http://ssp-standard.org/SSP1/SystemStructureDescription}DefaultExperiment")
    assert 99.0 < float(experiment.get("stopTime")) < 99.2


def test_a_user_path_for_another_geometry_file(tmp_path):
    program = tmp_path / "mine.toml"
    shutil.copy(PATHS / "short_path.toml", program)
    geometry = PATHS.parent / "geometry" / "gantry_tau_default.toml"
    if not geometry.exists():  # an installed package keeps the geometry elsewhere
        from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE as geometry
    assert main(["fmu", "--path", str(program), "--geometry", str(geometry), "--out", str(tmp_path / "out")]) == 0
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "GantryTau.ssp", "GantryTauController-fmi2.fmu", "GantryTauController-fmi3.fmu",
        "GantryTauDynamicPlant-fmi2.fmu", "GantryTauDynamicPlant-fmi3.fmu",
        "GantryTauPlant-fmi2.fmu", "GantryTauPlant-fmi3.fmu"]


def test_a_path_file_whose_name_is_no_resource_name_is_refused(tmp_path, capsys):
    program = tmp_path / "my path.toml"
    shutil.copy(PATHS / "short_path.toml", program)
    assert main(["fmu", "--path", str(program), "--out", str(tmp_path / "out")]) == 2  # a user error
    assert "rename the file" in capsys.readouterr().err and not (tmp_path / "out").exists()
