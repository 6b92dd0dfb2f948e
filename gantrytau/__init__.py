"""gantry-tau codegen: verified, reproducible kinematics of the 5-DoF Gantry-Tau."""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("gantrytau")  # one source: pyproject.toml
except PackageNotFoundError:  # a source tree used without installing it
    __version__ = "0+unknown"
