"""What the model descriptions tell a master (issue 13 parts 1 and 2): the dependencies of every
output and initial unknown, and FMI 3 units declared once and referred to by declaredType."""
from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile

import pytest

from gantrytau.fmu.build import build_all, fmu_path

MODELS = ("GantryTauController", "GantryTauPlant")


@pytest.fixture(scope="module")
def descriptions(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    return {(model, fmi): ET.fromstring(zipfile.ZipFile(fmu_path(model, fmi, folder)).read("modelDescription.xml"))
            for model in MODELS for fmi in (2, 3)}


def variables(root, fmi):
    """name -> (reference used by ModelStructure: FMI 2 index (1-based) / FMI 3 valueReference, element)."""
    if fmi == 2:
        return {v.get("name"): (str(i), v) for i, v in enumerate(root.find("ModelVariables"), start=1)}
    return {v.get("name"): (v.get("valueReference"), v) for v in root.find("ModelVariables")}


def structure(root, fmi):
    """(outputs, initial unknowns): reference -> its dependencies attribute (None when absent)."""
    s = root.find("ModelStructure")
    if fmi == 2:
        return ({u.get("index"): u.get("dependencies") for u in s.find("Outputs")},
                {u.get("index"): u.get("dependencies") for u in s.find("InitialUnknowns")})
    return ({u.get("valueReference"): u.get("dependencies") for u in s.findall("Output")},
            {u.get("valueReference"): u.get("dependencies") for u in s.findall("InitialUnknown")})


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmi", (2, 3))
def test_no_output_depends_on_an_input_at_the_same_point(descriptions, model, fmi):
    root = descriptions[(model, fmi)]
    named = variables(root, fmi)
    outputs, initial = structure(root, fmi)
    declared = {ref for ref, v in named.values() if v.get("causality") == "output"}
    assert set(outputs) == declared == set(initial)
    assert all(d == "" for d in outputs.values())  # declared, and empty: no direct feedthrough
    by_reference = {ref: (name, v) for name, (ref, v) in named.items()}
    for ref, dependencies in initial.items():
        assert dependencies is not None
        for d in dependencies.split():
            assert by_reference[d][1].get("causality") in ("input", "parameter"), (model, by_reference[ref][0], d)


@pytest.mark.parametrize("fmi", (2, 3))
def test_initial_dependencies_are_what_the_models_use(descriptions, fmi):
    plant, controller = descriptions[("GantryTauPlant", fmi)], descriptions[("GantryTauController", fmi)]

    def depends(root, name):
        named = variables(root, fmi)
        names = {ref: n for n, (ref, _) in named.items()}
        return {names[d] for d in structure(root, fmi)[1][named[name][0]].split()}

    for i in range(1, 6):
        assert depends(plant, f"q[{i}]") == {f"q_start[{i}]"}
        assert depends(controller, f"w_cmd[{i}]") == {f"q_meas[{i}]", "Kv", "feedforward", f"belt_ratio[{i}]",
                                                      f"lead[{i}]", "path"}
        assert depends(controller, f"q_ref[{i}]") == {"path"}
    assert depends(plant, "tcp[1]") == {f"q_start[{i}]" for i in range(1, 6)}
    # the plant's outputs need nothing from the controller to start: the loop has a start
    assert not any(depends(plant, name).intersection({f"w_cmd[{i}]" for i in range(1, 6)})
                   for name in ("status", *(f"tcp[{k}]" for k in range(1, 7))))


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_units_are_declared_once_and_referred_to(descriptions, model):
    root = descriptions[(model, 3)]
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    types = {t.get("name"): t.get("unit") for t in root.find("TypeDefinitions")}
    assert set(types.values()) <= units and len(set(types.values())) == len(types)
    fmi2_units = {v.get("name"): v[0].get("unit") for v in descriptions[(model, 2)].find("ModelVariables")}
    typed = 0
    for v in root.find("ModelVariables"):
        assert v.get("unit") is None, v.get("name")  # no unit on a variable itself (fmi-sim refuses it)
        if v.get("declaredType") is not None:
            assert types[v.get("declaredType")] == fmi2_units[v.get("name")]
            typed += 1
        else:
            assert fmi2_units[v.get("name")] is None
    assert typed > 10


def _fmi_sim():
    """make fmi-sim's build (build/tools), else one on PATH or in ~/.cargo/bin."""
    import os
    import shutil
    from pathlib import Path

    built = Path(__file__).resolve().parents[1] / "build" / "tools" / "bin" / "fmi-sim"
    return (str(built) if built.exists() else None) or shutil.which("fmi-sim") \
        or shutil.which(os.path.expanduser("~/.cargo/bin/fmi-sim"))


@pytest.mark.skipif(_fmi_sim() is None, reason="fmi-sim is not built here (make fmi-sim)")
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("fmi", (2, 3))
def test_fmi_sim_runs_each_fmu(tmp_path, model, fmi):
    """fmi-sim 0.7.0 (Rust) refused the FMI 3 FMUs while their variables carried units of their own."""
    import csv
    import subprocess

    folder = tmp_path / "fmu"
    build_all(folder, versions=(fmi,))
    out = tmp_path / "out.csv"
    ran = subprocess.run([_fmi_sim(), "--model", str(fmu_path(model, fmi, folder)), "-o", str(out), "co-simulation",
                          "--step", "0.001", "-f", "0.05", "-n", "0"], capture_output=True, text=True, timeout=120)
    assert ran.returncode == 0, ran.stderr[-2000:]
    rows = list(csv.reader(out.open()))
    assert rows[0][0] == "time" and ("q[1]" in rows[0] or "w_cmd[1]" in rows[0]) and len(rows) == 52
