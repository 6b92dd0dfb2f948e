"""gantry-tau codegen: verified, reproducible kinematics of the 5-DoF Gantry-Tau.

The package follows the pipeline: core (the interface table, errors, files) -> model (geometry,
limits, drive train) -> derive (SymPy, CasADi) -> codegen (templates into generated/) ->
kinematics (the C backend and its Python twin) -> machine -> dynamics, path -> fmu -> studies, viz,
calibration, and the
command line (cli) on top, which nothing imports.
"""
from importlib.metadata import PackageNotFoundError, version

from gantrytau import _compat

try:
    __version__ = version("gantrytau")  # one source: pyproject.toml
except PackageNotFoundError:  # a source tree used without installing it
    __version__ = "0+unknown"

_compat.install()

# the public API at the package root, loaded on first use so that `import gantrytau` stays cheap
PUBLIC = {
    "Kinematics": "gantrytau.kinematics.api",
    "UserError": "gantrytau.core.errors",
    "load_geometry": "gantrytau.model.geometry",
    "load_drive_train": "gantrytau.model.drive_train",
    "Machine": "gantrytau.machine.machine",
    "default_machine": "gantrytau.machine.machine",
    "load_machine": "gantrytau.machine.folder",
    "generate_machine": "gantrytau.machine.generate",
    "load_path_program": "gantrytau.path.program",
    "make_trajectory": "gantrytau.path.planner",
    "plan_and_check": "gantrytau.path.check",
    "cosimulate_path": "gantrytau.fmu.master",
    "inverse_dynamics": "gantrytau.dynamics.inverse",
    "inverse_dynamics_batch": "gantrytau.dynamics.inverse",
    "InverseDynamics": "gantrytau.dynamics.inverse",
    "Payload": "gantrytau.dynamics.inverse",
}
__all__ = sorted(PUBLIC)


def __getattr__(name: str):
    if name in PUBLIC:
        import importlib

        return getattr(importlib.import_module(PUBLIC[name]), name)
    raise AttributeError(f"module 'gantrytau' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *PUBLIC])
