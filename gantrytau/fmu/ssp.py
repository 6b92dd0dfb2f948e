"""GantryTau.ssp (issue 13 part 3): the system both FMUs make, for any SSP-reading tool.

SystemStructure.ssd names the plant and controller FMUs (FMI 2, in resources/), their ten
connections (w_cmd[i] controller -> plant, q[i] plant -> q_meas[i] controller), the plant's
tcp[1..6] as the system's outputs, each component's parameter set (every parameter with its
default, read from the FMU) and the default experiment (the SHORT PATH's length). The
plant comes first among the elements: fmu-manipulation-toolbox's fmucontainer cuts the loop
before the first element, and initialized first the plant needs nothing from the controller, so
the container it builds from this file runs the pair as `gantrytau cosim` does, to the bit.
Written all or nothing, byte-identical for the same FMUs.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from gantrytau.codegen.templating import environment

from gantrytau.fmu.build import BUILD, fmu_path, write_zip
from gantrytau.fmu.variables import SHORT_PATH_TIME

SSP_NAME = "GantryTau.ssp"


def _names(base: str, count: int) -> list[str]:
    return [f"{base}[{i}]" for i in range(1, count + 1)]


def fmu_parameters(fmu: Path) -> list[dict]:
    """Every parameter of an FMI 2 FMU with its start value, as an SSV parameter set holds it."""
    root = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    parameters = []
    for variable in root.find("ModelVariables"):
        if variable.get("causality") != "parameter":
            continue
        typed = variable[0]
        parameters.append({"name": variable.get("name"), "type": typed.tag, "value": typed.get("start")})
    return parameters


def ssd_text(stop_time: float, parameters: dict[str, list[dict]]) -> str:
    """The system description; parameters: per component ("plant", "controller"), its parameter set."""
    plant = {"name": "plant", "file": fmu_path("GantryTauPlant", 2, Path(".")).name,
             "connectors": [{"name": n, "kind": "input"} for n in _names("w_cmd", 5)]
             + [{"name": n, "kind": "output"} for n in _names("q", 5) + _names("tcp", 6)],
             "parameters": parameters["plant"]}
    controller = {"name": "controller", "file": fmu_path("GantryTauController", 2, Path(".")).name,
                  "connectors": [{"name": n, "kind": "input"} for n in _names("q_meas", 5)]
                  + [{"name": n, "kind": "output"} for n in _names("w_cmd", 5)],
                  "parameters": parameters["controller"]}
    connections = ([{"start_element": "controller", "start": n, "end_element": "plant", "end": n}
                    for n in _names("w_cmd", 5)]
                   + [{"start_element": "plant", "start": q, "end_element": "controller", "end": m}
                      for q, m in zip(_names("q", 5), _names("q_meas", 5))]
                   + [{"start_element": "plant", "start": n, "end_element": None, "end": n} for n in _names("tcp", 6)])
    return environment().get_template("ssp/SystemStructure.ssd.jinja").render(
        description="Gantry-Tau: path planner and position controller driving five servo axes",
        system_outputs=_names("tcp", 6), components=[plant, controller], connections=connections,
        stop_time=repr(float(stop_time)))


def build_ssp(folder: Path = BUILD, stop_time: float = SHORT_PATH_TIME) -> Path:
    """folder/GantryTau.ssp from the FMI 2 FMUs in folder (build_all writes them); the stop time
    is the FMUs' default experiment's (the SHORT PATH)."""
    files = {"plant": fmu_path("GantryTauPlant", 2, folder), "controller": fmu_path("GantryTauController", 2, folder)}
    # each component's parameters with their defaults: one place to see and tune them
    members = {"SystemStructure.ssd": ssd_text(stop_time, {name: fmu_parameters(path)
                                                          for name, path in files.items()}).encode()}
    for path in files.values():
        members[f"resources/{path.name}"] = path.read_bytes()
    target = Path(folder) / SSP_NAME
    write_zip(members, target)  # sorted entries, fixed dates: the same FMUs give the same bytes
    return target
