"""GantryTau.ssp (issue 13 part 3): the system file, valid against the SSP schema, and a master we
did not write (fmu-manipulation-toolbox's fmucontainer) building from it alone, no hand wiring,
a container FMU that runs the pair exactly as `gantrytau cosim` does."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gantrytau.fmu.build import build_all
from gantrytau.fmu.master import cosimulate
from gantrytau.fmu.ssp import build_ssp


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder, versions=(2,))
    return folder, build_ssp(folder)


def test_the_ssd_is_valid_and_complete(built):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(built[1]), validate=True)  # fmpy checks it against the SSP 1.0 schema
    assert [e.name for e in ssd.system.elements] == ["plant", "controller"]
    pairs = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    for i in range(1, 6):
        assert ("controller", f"w_cmd[{i}]", "plant", f"w_cmd[{i}]") in pairs
        assert ("plant", f"q[{i}]", "controller", f"q_meas[{i}]") in pairs
    assert sum(1 for p in pairs if p[2] is not None) == 10
    assert {c.name for c in ssd.system.connectors} == {f"tcp[{i}]" for i in range(1, 7)}


def test_each_component_carries_its_parameter_set(built):
    import xml.etree.ElementTree as ET
    import zipfile

    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    root = ET.fromstring(zipfile.ZipFile(built[1]).read("SystemStructure.ssd"))
    values = {}
    for component in root.iterfind(".//ssd:Component", ns):
        for parameter in component.iterfind(".//ssv:Parameter", ns):
            values[(component.get("name"), parameter.get("name"))] = parameter[0].get("value")
    assert values[("controller", "Kv")] == "50.0" and values[("controller", "path")] == "short_path"
    assert float(values[("plant", "w_max")]) == pytest.approx(3000 * 2 * np.pi / 60)
    assert ("plant", "q_start[1]") in values and ("controller", "lead[5]") in values


def test_rebuilt_ssp_is_byte_identical(built, tmp_path):
    folder, ssp = built
    first = ssp.read_bytes()
    assert build_ssp(folder).read_bytes() == first


def test_fmucontainer_from_the_ssp_runs_as_gantrytau_cosim(built, tmp_path):
    from fmpy import simulate_fmu

    folder, ssp = built
    work = tmp_path / "container"
    work.mkdir()
    (work / ssp.name).write_bytes(ssp.read_bytes())
    fmucontainer = Path(sys.executable).parent / "fmucontainer"
    ran = subprocess.run([str(fmucontainer), "-container", f"{ssp.name}:0.001", "-fmu-directory", str(work),
                          "-no-auto-input", "-no-auto-output", "-no-auto-link"],
                         cwd=work, capture_output=True, text=True)
    container = work / "GantryTau.fmu"
    assert ran.returncode == 0 and container.exists(), ran.stdout[-2000:] + ran.stderr[-2000:]
    theirs = simulate_fmu(str(container), step_size=0.001, output_interval=0.001, stop_time=85.1,
                          output=[f"tcp[{i}]" for i in range(1, 7)])
    ours = cosimulate(folder=folder, fmi=2)
    columns = ("tcp_X", "tcp_Y", "tcp_Z", "tcp_alpha", "tcp_beta", "tcp_gamma")
    ours_tcp = np.column_stack([ours.column(n) for n in columns])
    theirs_tcp = np.column_stack([theirs[f"tcp[{i}]"] for i in range(1, 7)])
    assert theirs_tcp.shape == ours_tcp.shape
    assert np.max(np.abs(theirs_tcp - ours_tcp)) <= 1e-9
