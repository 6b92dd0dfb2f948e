"""GantryTau.ssp (issue 13 part 3): the system both FMUs make, for any SSP-reading tool.

SystemStructure.ssd names the plant and controller FMUs (FMI 2, in resources/), their ten
connections (w_cmd[i] controller -> plant, q[i] plant -> q_meas[i] controller), the plant's
tcp[1..6] as the system's outputs, and the default experiment (the SHORT PATH's length). The
plant comes first among the elements: fmu-manipulation-toolbox's fmucontainer cuts the loop
before the first element, and initialized first the plant needs nothing from the controller, so
the container it builds from this file runs the pair as `gantrytau cosim` does, to the bit.
Written all or nothing, byte-identical for the same FMUs.
"""
from __future__ import annotations

from pathlib import Path

from gantrytau.codegen.templating import environment

from .build import BUILD, fmu_path, write_zip

SSP_NAME = "GantryTau.ssp"


def _names(base: str, count: int) -> list[str]:
    return [f"{base}[{i}]" for i in range(1, count + 1)]


def ssd_text(stop_time: float) -> str:
    plant = {"name": "plant", "file": fmu_path("GantryTauPlant", 2, Path(".")).name,
             "connectors": [{"name": n, "kind": "input"} for n in _names("w_cmd", 5)]
             + [{"name": n, "kind": "output"} for n in _names("q", 5) + _names("tcp", 6)]}
    controller = {"name": "controller", "file": fmu_path("GantryTauController", 2, Path(".")).name,
                  "connectors": [{"name": n, "kind": "input"} for n in _names("q_meas", 5)]
                  + [{"name": n, "kind": "output"} for n in _names("w_cmd", 5)]}
    connections = ([{"start_element": "controller", "start": n, "end_element": "plant", "end": n}
                    for n in _names("w_cmd", 5)]
                   + [{"start_element": "plant", "start": q, "end_element": "controller", "end": m}
                      for q, m in zip(_names("q", 5), _names("q_meas", 5))]
                   + [{"start_element": "plant", "start": n, "end_element": None, "end": n} for n in _names("tcp", 6)])
    return environment().get_template("ssp/SystemStructure.ssd.jinja").render(
        description="Gantry-Tau: path planner and position controller driving five servo axes",
        system_outputs=_names("tcp", 6), components=[plant, controller], connections=connections,
        stop_time=repr(float(stop_time)))


def build_ssp(folder: Path = BUILD, stop_time: float = 85.1) -> Path:
    """folder/GantryTau.ssp from the FMI 2 FMUs in folder (build_all writes them); the stop time
    is the FMUs' default experiment's (the SHORT PATH)."""
    members = {"SystemStructure.ssd": ssd_text(stop_time).encode()}
    for model in ("GantryTauPlant", "GantryTauController"):
        path = fmu_path(model, 2, folder)
        members[f"resources/{path.name}"] = path.read_bytes()
    target = Path(folder) / SSP_NAME
    write_zip(members, target)  # sorted entries, fixed dates: the same FMUs give the same bytes
    return target
