"""`gantrytau generate`: a machine folder for a changed geometry builds with CMake, installs a
CMake package and a pkg-config file that a C program links against, and its IK is the model
of that geometry (the SymPy kernels and the independent link lengths)."""
import json
import math
import shutil
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import kernels as sympy_kernels
from gantrytau.geometry import DEFAULT_GEOMETRY_FILE, load_geometry

from conftest import ReferenceModel

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("pkg-config") is None,
                                reason="needs cmake and pkg-config")

HOME = (0.6542, 0.7964, 1.0886, 0.0, 0.0)
PROGRAM = r"""
#include <stdio.h>
#include "gantrytau.h"
int main(void)
{
    const double pose[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
    gt_solution s;
    int link;
    gt_status status = gt_ik(pose, 0, &s, &link);
    printf("%s %s %.17g %.17g %.17g %.17g %.17g %.17g\n", gt_status_name(status), gt_geometry_hash(), s.beta,
           s.q[0], s.q[1], s.q[2], s.q[3], s.q[4]);
    return status == GT_OK ? 0 : 1;
}
"""


def run(*command, **options):
    return subprocess.run(list(map(str, command)), check=True, capture_output=True, text=True, **options)


@pytest.fixture(scope="module")
def machine(tmp_path_factory):
    """A geometry with links A, D and E 1 cm longer, generated, built and installed."""
    folder = tmp_path_factory.mktemp("machine")
    geometry_file = folder / "longer.toml"
    geometry_file.write_text(DEFAULT_GEOMETRY_FILE.read_text().replace("length = 1.25", "length = 1.26"))
    out, prefix = folder / "machine", folder / "prefix"
    run(sys.executable, "-m", "gantrytau.cli", "generate", "--geometry", geometry_file, "--out", out)
    run("cmake", "-S", out, "-B", folder / "build", "-DCMAKE_BUILD_TYPE=Release")
    run("cmake", "--build", folder / "build")
    run("cmake", "--install", folder / "build", "--prefix", prefix)
    return {"folder": folder, "out": out, "prefix": prefix, "geometry": load_geometry(geometry_file)}


def _solution(output: str):
    status, geometry_hash, *numbers = output.split()
    return status, geometry_hash, float(numbers[0]), [float(v) for v in numbers[1:]]


def _check_against_the_model(geometry, beta, q):
    """q equals the SymPy actuator formulas of this geometry at this beta, and all six link
    equations hold (an independent numpy model)."""
    kernel = sympy_kernels.actuators_kernel(geometry)
    arguments = [s for _, symbols in kernel.inputs for s in symbols]
    values = [v for output in kernel.outputs for v in output.values]
    actuators = sp.lambdify(arguments, values, modules=[{"safe_inverse": lambda x: 1 / x, "safe_sqrt": math.sqrt},
                                                        "math"])
    x, y, z, a, g = HOME
    trig = [x, y, z, math.cos(a), math.sin(a), math.cos(g), math.sin(g), math.cos(beta), math.sin(beta)]
    q1, q2, q4, q5, _, _ = actuators(*trig, -1.0, -1.0, q[2])
    assert np.max(np.abs(np.array([q1, q2, q4, q5]) - np.array([q[0], q[1], q[3], q[4]]))) <= 1e-12
    errors = ReferenceModel(geometry).length_errors((x, y, z, a, beta, g), q)
    assert max(abs(e) for e in errors.values()) <= 1e-12


def test_the_manifest_records_the_geometry_the_files_and_the_op_counts(machine):
    manifest = json.loads((machine["out"] / "manifest.json").read_text())
    assert manifest["format"] == "gantrytau-machine 1"
    assert manifest["geometry_hash"] == machine["geometry"].content_hash()
    assert set(manifest["op_counts"]) == {"w_poly_coefficients", "arm3_equations", "actuators", "jacobians",
                                          "constraints", "constraints_dq"}
    for name in ("include/gantrytau.h", "src/gantrytau.c", "CMakeLists.txt", "lib/libgantrytau.so", "geometry.toml"):
        assert name in manifest["files"]
    import hashlib
    for name, digest in manifest["files"].items():
        assert hashlib.sha256((machine["out"] / name).read_bytes()).hexdigest() == digest, name


def test_a_program_built_with_find_package_solves_that_geometry(machine):
    consumer = machine["folder"] / "consumer"
    consumer.mkdir()
    (consumer / "main.c").write_text(PROGRAM)
    (consumer / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(consumer C)\nfind_package(gantrytau REQUIRED)\n"
        "add_executable(consumer main.c)\ntarget_link_libraries(consumer gantrytau::gantrytau_static)\n")
    run("cmake", "-S", consumer, "-B", consumer / "build", f"-DCMAKE_PREFIX_PATH={machine['prefix']}")
    run("cmake", "--build", consumer / "build")
    status, geometry_hash, beta, q = _solution(run(consumer / "build" / "consumer").stdout)
    assert status == "ok" and geometry_hash == machine["geometry"].content_hash()
    _check_against_the_model(machine["geometry"], beta, q)


def test_a_program_built_with_pkg_config_solves_that_geometry(machine, tmp_path):
    (tmp_path / "main.c").write_text(PROGRAM)
    environment = {"PKG_CONFIG_PATH": str(machine["prefix"] / "lib" / "pkgconfig"), "PATH": "/usr/bin:/bin"}
    flags = run("pkg-config", "--cflags", "--libs", "--static", "gantrytau", env=environment).stdout.split()
    run("gcc", "-std=c99", tmp_path / "main.c", *flags, "-o", tmp_path / "program",
        "-Wl,-rpath," + str(machine["prefix"] / "lib"))
    status, geometry_hash, beta, q = _solution(run(tmp_path / "program").stdout)
    assert status == "ok" and geometry_hash == machine["geometry"].content_hash()
    _check_against_the_model(machine["geometry"], beta, q)


def test_generate_refuses_a_folder_that_is_not_a_machine_folder_and_writes_nothing(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", "generate", "--geometry", str(DEFAULT_GEOMETRY_FILE),
                             "--out", str(out)], capture_output=True, text=True)
    assert result.returncode == 2 and "is not a machine folder" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"] and [p.name for p in out.iterdir()] == ["notes.txt"]


def test_generate_without_a_compiler_says_what_to_install_and_writes_nothing(tmp_path):
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", "generate", "--geometry", str(DEFAULT_GEOMETRY_FILE),
                             "--out", str(tmp_path / "machine")], capture_output=True, text=True,
                            env=dict(__import__("os").environ, CC=str(tmp_path / "no-compiler")))
    assert result.returncode == 2 and "needs a C99 compiler" in result.stderr and "install gcc" in result.stderr
    assert list(tmp_path.iterdir()) == []
