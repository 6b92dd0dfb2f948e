"""The import paths of gantrytau 0.1 before its subpackages, kept working as aliases.

`import gantrytau.api` gives the module gantrytau.kinematics.api itself (the same object, so a
patch through either name is seen through both). New code imports the new paths; this table is
the only place the old ones are written.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys

MOVED = {
    "gantrytau.abi": "gantrytau.core.abi",
    "gantrytau.animation": "gantrytau.viz.animation",
    "gantrytau.api": "gantrytau.kinematics.api",
    "gantrytau.batch": "gantrytau.kinematics.batch",
    "gantrytau.c_backend": "gantrytau.kinematics.c_backend",
    "gantrytau.compiler": "gantrytau.core.compiler",
    "gantrytau.cpus": "gantrytau.core.cpus",
    "gantrytau.derive.kernels": "gantrytau.derive.kernel_expressions",
    "gantrytau.derive.kernels_3dof": "gantrytau.derive.kernel_expressions_3dof",
    "gantrytau.derive.model": "gantrytau.derive.symbolic_model",
    "gantrytau.drawing": "gantrytau.viz.drawing",
    "gantrytau.drive_train": "gantrytau.model.drive_train",
    "gantrytau.errors": "gantrytau.core.errors",
    "gantrytau.files": "gantrytau.core.files",
    "gantrytau.generated.python.kernels": "gantrytau.machine.default_kernels",
    "gantrytau.generated.python.kernels_3dof": "gantrytau.machine.default_kernels_3dof",
    "gantrytau.geometry": "gantrytau.model.geometry",
    "gantrytau.geometry_check": "gantrytau.derive.geometry_check",
    "gantrytau.geometry_limits": "gantrytau.model.limits",
    "gantrytau.info": "gantrytau.studies.info",
    "gantrytau.limit_check": "gantrytau.kinematics.limit_margins",
    "gantrytau.machine_folder": "gantrytau.machine.generate",
    "gantrytau.mjcf": "gantrytau.viz.mjcf",
    "gantrytau.mobility": "gantrytau.model.mobility",
    "gantrytau.mujoco_check": "gantrytau.viz.mujoco_verify",
    "gantrytau.path_program": "gantrytau.path.program",
    "gantrytau.planner": "gantrytau.path.planner",
    "gantrytau.plots": "gantrytau.viz.plots",
    "gantrytau.preflight": "gantrytau.path.preflight",
    "gantrytau.resources": "gantrytau.core.resources",
    "gantrytau.solver": "gantrytau.kinematics.python_twin",
    "gantrytau.sweep": "gantrytau.studies.sweep",
    "gantrytau.three_dof": "gantrytau.kinematics.three_dof",
    "gantrytau.toml_files": "gantrytau.core.toml_files",
    "gantrytau.velocities": "gantrytau.cli.studies",
    "gantrytau.workspace": "gantrytau.studies.workspace",
}
# packages that exist only as old paths (their modules moved elsewhere)
OLD_PACKAGES = ("gantrytau.generated", "gantrytau.generated.python")


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, name, path=None, target=None):
        if name in MOVED or name in OLD_PACKAGES:
            return importlib.machinery.ModuleSpec(name, self, is_package=name in OLD_PACKAGES)
        return None

    def create_module(self, spec):
        if spec.name in MOVED:
            module = importlib.import_module(MOVED[spec.name])
            self._spec = module.__spec__  # importlib sets the alias's spec on it: put the module's back
            return module
        return None  # an empty package

    def exec_module(self, module):
        if module.__name__ != module.__spec__.name:
            module.__spec__ = self._spec


def install() -> None:
    # first: the wheel's data folder gantrytau/resources/ would otherwise be found as a namespace
    # package under the old name gantrytau.resources (it asks only for the names in its table)
    if not any(isinstance(finder, _OldPaths) for finder in sys.meta_path):
        sys.meta_path.insert(0, _OldPaths())
