"""The package's files: the pipeline's data folders and what the wheel build compiled.

The Python is the package itself (its import path is its file path); the folders beside it in
the repository hold what is not Python, or is generated:

    geometry/     the default geometry and drive train
    paths/        the shipped path programs
    templates/    the jinja templates
    runtime/      the hand-written C solvers and planner (runtime/c)
    generated/    the generated C headers, Python kernels and geometry copy
    fmu/          the FMUs' C sources (fmu/c)

In a source checkout they are the repository's own folders, beside gantrytau/; an installed
wheel carries copies in gantrytau/resources/ (pyproject.toml, [tool.scikit-build.wheel.packages]).
The wheel build (CMakeLists.txt) adds gantrytau/prebuilt/: the default machine's compiled
library and its four FMUs. Nothing here is ever written to: an installed package stays as pip
left it, and whatever is built at run time goes to cache_folder().
"""
from __future__ import annotations

import importlib.util
import os
from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

FOLDERS = ("geometry", "paths", "templates", "runtime", "generated", "fmu")
CACHE_VARIABLE = "GANTRYTAU_CACHE"
# the package folder (installed unpacked: wheels are never zipped); an editable install's
# importlib.resources view also spans the checkout's other folders, so the module's own place
PACKAGE = Path(importlib.util.find_spec("gantrytau").origin).parent


def folder(name: str) -> Path:
    """A data folder as a file-system path: the wheel's copy, else the checkout's own."""
    if name not in FOLDERS:
        raise KeyError(f"no resource folder {name!r}; there are {', '.join(FOLDERS)}")
    installed = PACKAGE / "resources" / name
    return installed if installed.is_dir() else PACKAGE.parent / name


def prebuilt() -> Path:
    """What the wheel build compiled, where the installer put it (an editable install too keeps
    it in site-packages); absent in a source tree used without installing it."""
    try:
        return Path(distribution("gantrytau").locate_file("gantrytau/prebuilt"))
    except PackageNotFoundError:
        return PACKAGE / "prebuilt"


def cache_folder(kind: str) -> Path:
    """A writable folder for what is built at run time, outside the installed package:
    $GANTRYTAU_CACHE, else $XDG_CACHE_HOME/gantrytau, else ~/.cache/gantrytau."""
    base = os.environ.get(CACHE_VARIABLE) or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "gantrytau")
    return Path(base) / kind


def is_checkout() -> bool:
    """The resources are a source checkout's own folders (generated/ beside pyproject.toml), so
    that `gantrytau regenerate` may rewrite them; an installed package is never written to."""
    return not (PACKAGE / "resources").is_dir() and (PACKAGE.parent / "pyproject.toml").is_file()


def file_or_shipped(path: str | Path, shipped: dict[str, Path]) -> Path:
    """An input file as the user named it: the file when it exists, else the shipped one of that
    name (`short_path`, `default`); else the path as given, so that the loader's own message
    names the missing file. The command line and the Python API take the same names."""
    if Path(path).exists() or str(path) not in shipped:
        return Path(path)
    return shipped[str(path)]

