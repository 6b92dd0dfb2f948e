"""The package's files, found through importlib.resources.

The repository's pipeline folders are mapped into the package (pyproject.toml,
[tool.scikit-build.wheel.packages]), so the same lookup serves a checkout (an editable install
points these packages at the repository's folders) and an installed wheel (which holds copies):

    gantrytau.resources.geometry    geometry/    the default geometry and drive train
    gantrytau.resources.paths       paths/       the shipped path programs
    gantrytau.resources.templates   templates/   the jinja templates
    gantrytau.resources.runtime     runtime/     the hand-written C solvers and planner
    gantrytau.generated             generated/   the generated C headers, Python kernels, geometry copy
    gantrytau.fmu                   fmu/         the FMU build and its C sources (fmu/c)

The wheel build (CMakeLists.txt) adds gantrytau/prebuilt/: the default machine's compiled
library and its four FMUs. Nothing here is ever written to: an installed package stays as pip
left it, and whatever is built at run time goes to cache_folder().
"""
from __future__ import annotations

import importlib.util
import os
from importlib.metadata import PackageNotFoundError, distribution
from importlib.resources import files
from pathlib import Path

FOLDERS = {"geometry": "gantrytau.resources.geometry", "paths": "gantrytau.resources.paths",
           "templates": "gantrytau.resources.templates", "runtime": "gantrytau.resources.runtime",
           "generated": "gantrytau.generated", "fmu": "gantrytau.fmu"}
CACHE_VARIABLE = "GANTRYTAU_CACHE"


def folder(name: str) -> Path:
    """A resource folder as a file-system path (wheels are installed unpacked, never zipped)."""
    found = files(FOLDERS[name])
    if isinstance(found, Path):
        return found
    # a data folder has no __init__.py: importlib.resources gives a namespace package's
    # MultiplexedPath over its locations, and each of ours has one
    locations = importlib.util.find_spec(FOLDERS[name]).submodule_search_locations
    return next(Path(p) for p in locations if Path(p).is_dir())


def prebuilt() -> Path:
    """What the wheel build compiled, where the installer put it (an editable install too keeps
    it in site-packages); absent in a source tree used without installing it."""
    try:
        return Path(distribution("gantrytau").locate_file("gantrytau/prebuilt"))
    except PackageNotFoundError:
        return Path(str(files("gantrytau"))) / "prebuilt"


def cache_folder(kind: str) -> Path:
    """A writable folder for what is built at run time, outside the installed package:
    $GANTRYTAU_CACHE, else $XDG_CACHE_HOME/gantrytau, else ~/.cache/gantrytau."""
    base = os.environ.get(CACHE_VARIABLE) or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "gantrytau")
    return Path(base) / kind


def is_checkout() -> bool:
    """The resources are a source checkout's own folders (generated/ beside pyproject.toml), so
    that `gantrytau regenerate` may rewrite them; an installed package is never written to."""
    return (folder("generated").resolve().parent / "pyproject.toml").is_file()
