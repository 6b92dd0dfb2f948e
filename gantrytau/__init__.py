"""gantry-tau codegen: verified, reproducible kinematics of the 5-DoF Gantry-Tau.

The package follows the pipeline: core (the interface table, errors, files) -> model (geometry,
limits, drive train) -> derive (SymPy, CasADi) -> codegen (templates into generated/) ->
kinematics (the C backend and its Python twin) -> machine -> path -> fmu -> studies, viz, and the
command line (cli) on top, which nothing imports.
"""
from importlib.metadata import PackageNotFoundError, version

from gantrytau import _compat

try:
    __version__ = version("gantrytau")  # one source: pyproject.toml
except PackageNotFoundError:  # a source tree used without installing it
    __version__ = "0+unknown"

_compat.install()
