"""Every build of the library stays the Python twin bit for bit with a compiler that would fuse.

clang with -march=native fuses a * b + c into one FMA by default, one rounding where the Python
twin rounds twice. Every build of the library takes runtime/c/cflags.txt, whose -ffp-contract=off
forbids it: the C backend's library, an FMU's binary and a machine folder's (by its generator and
by its CMake project) are each built here with that compiler, loaded from where they were built,
and agree with the Python twin bit for bit; the same build without the flag, the control, does
not (so each test can fail). Skipped without clang or a CPU with FMA."""
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from gantrytau.core.compiler import CFLAGS
from gantrytau.kinematics import c_backend
from gantrytau.kinematics import python_twin
from gantrytau.machine import default_kernels
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE

CLANG = shutil.which("clang") or shutil.which("clang-16") or shutil.which("clang-14")
NO_CONTRACT = "-ffp-contract=off"
POSES = 60


def _has_fma() -> bool:
    try:
        return " fma " in Path("/proc/cpuinfo").read_text().replace("\n", " ") + " "
    except OSError:
        return False


pytestmark = [pytest.mark.skipif(CLANG is None, reason="needs clang"),
              pytest.mark.skipif(not _has_fma(), reason="needs a CPU with fused multiply-adds")]


@pytest.fixture
def fusing_compiler(tmp_path, monkeypatch):
    """CC: clang -march=native, which fuses wherever it may; and a cache of the test's own, so
    that no library built before (by another compiler) can be served."""
    compiler = tmp_path / "fusing-cc"
    compiler.write_text(f'#!/bin/sh\nexec {CLANG} -march=native "$@"\n')
    compiler.chmod(0o755)
    monkeypatch.setenv("CC", str(compiler))
    monkeypatch.setenv("GANTRYTAU_CACHE", str(tmp_path / "cache"))
    return compiler


def _built_by_clang(binary: bytes) -> bool:
    return b"clang version" in binary  # the compiler's mark in .comment (gcc's reads "GCC: ...")


def _loaded(path: Path) -> bool:
    """This process has mapped the file at path (not a library of the same name elsewhere)."""
    return str(Path(path).resolve()) in Path("/proc/self/maps").read_text()


def _load(path: Path, geometry_hash: str) -> c_backend.CLibrary:
    library = c_backend.CLibrary(path, geometry_hash, f"the library built by clang ({path})")
    assert _loaded(path) and _built_by_clang(Path(path).read_bytes()), path
    return library


def _solution(result):
    status, link, solution = result
    return status, link, None if solution is None else (solution[0], tuple(solution[1]), solution[2])


def _differences(library, twin) -> int:
    """Of POSES reachable poses, those where the IK or a warm-started FK differs from the twin's."""
    rng = np.random.default_rng(11)
    differ = compared = 0
    while compared < POSES:
        pose = (rng.uniform(0.3, 1.9), rng.uniform(0.6, 1.0), rng.uniform(0.65, 1.2), rng.uniform(-0.3, 0.3),
                rng.uniform(-0.3, 0.3))
        solved = library.ik(pose)
        if solved[0] != 0:
            continue
        beta, q, _ = solved[2]
        guess = tuple(float(v) for v in np.array((*pose[:4], beta, pose[4])) + 0.05 * rng.uniform(-1, 1, 6))
        differ += _solution(solved) != _solution(twin.ik(pose)) or library.fk(q, guess) != twin.fk(q, guess)
        compared += 1
    return differ


def test_the_c_backend_built_by_a_fusing_compiler_is_the_python_twin_bit_for_bit(fusing_compiler, tmp_path,
                                                                                 monkeypatch):
    """Built by build_library itself (the cache's path; Kinematics("c") would serve the
    packaged library, built by another compiler) and loaded from there."""
    path = c_backend.build_library(tmp_path / "lib")
    assert path.parent == tmp_path / "lib"
    library = _load(path, default_kernels.GEOMETRY_HASH)
    monkeypatch.setattr(c_backend, "LIBRARY_CFLAGS", tuple(f for f in c_backend.LIBRARY_CFLAGS if f != NO_CONTRACT))
    control = _load(c_backend.build_library(tmp_path / "control"), default_kernels.GEOMETRY_HASH)
    assert _differences(library, python_twin) == 0
    assert _differences(control, python_twin) > POSES // 2  # 60 of 60 when this was written


# ---------------------------------------------------------------- an FMU

STEP, STEPS = 0.001, 300
W_CMD = (60.0, -40.0, 50.0, 30.0, -30.0)  # rad/s: a few cm of travel from the home pose


def _plant_fmu(folder: Path) -> Path:
    """The default machine's plant FMU (FMI 2), built as build_all builds it, with $CC."""
    from gantrytau.fmu import build
    from gantrytau.machine.machine import default_machine

    machine = default_machine()
    plant = next(model for model in build.models(machine) if model.name == "GantryTauPlant")
    files = build.render_fmu(plant, 2, machine)
    with tempfile.TemporaryDirectory() as work:
        binary = build.compile_binary(plant, 2, files, Path(work))
    assert _built_by_clang(binary)
    files[f"binaries/{build.BINARY_DIR[2]}/{plant.name}.so"] = binary
    target = build.fmu_path(plant.name, 2, folder)
    build.write_zip(files, target)
    return target


def _tcp_differences(fmu: Path, unzip: Path) -> tuple[int, int]:
    """Run the plant under fmpy (speed commands held), and at each measurement compare its tool pose
    with the twin's FK of its actuator positions, warm-started as the plant's from the pose
    before: (measurements that differ, measurements)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    description = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(guid=description.guid, unzipDirectory=extract(str(fmu), unzipdir=str(unzip)),
                      modelIdentifier="GantryTauPlant", instanceName="fma")
    slave.instantiate()
    try:
        assert _loaded(unzip / "binaries" / "linux64" / "GantryTauPlant.so")
        q_refs = [vr[f"q[{i + 1}]"] for i in range(5)]
        tcp_refs = [vr[f"tcp[{i + 1}]"] for i in range(6)]
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.setReal([vr[f"w_cmd[{i + 1}]"] for i in range(5)], list(W_CMD))
        twin_pose, differ = None, 0
        for step in range(STEPS + 1):
            if step > 0:
                slave.doStep(currentCommunicationPoint=(step - 1) * STEP, communicationStepSize=STEP)
            q, tcp = slave.getReal(q_refs), slave.getReal(tcp_refs)
            status, pose, _ = python_twin.fk(q, twin_pose)
            assert status == 0, (step, q)
            differ += list(pose) != list(tcp)
            twin_pose = pose
        return differ, STEPS + 1
    finally:
        slave.terminate()
        slave.freeInstance()


def test_the_plant_fmu_built_by_a_fusing_compiler_measures_as_the_python_twin(fusing_compiler, tmp_path, monkeypatch):
    pytest.importorskip("fmpy")
    from gantrytau.fmu import build

    fused = _plant_fmu(tmp_path / "fused")
    monkeypatch.setattr(build, "CFLAGS", tuple(f for f in build.CFLAGS if f != NO_CONTRACT))
    control = _plant_fmu(tmp_path / "control")
    assert _tcp_differences(fused, tmp_path / "fused-unzipped") == (0, STEPS + 1)
    differ, measured = _tcp_differences(control, tmp_path / "control-unzipped")
    assert differ > measured // 2


# ---------------------------------------------------------------- a machine folder

def _cmake_library(source: Path, build: Path, compiler: Path) -> Path:
    subprocess.run(["cmake", "-S", str(source), "-B", str(build), f"-DCMAKE_C_COMPILER={compiler}",
                    "-DCMAKE_BUILD_TYPE=Release"], check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build), "--target", "gantrytau_shared"], check=True, capture_output=True)
    return (build / "libgantrytau.so").resolve()


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
def test_a_machine_folder_built_by_a_fusing_compiler_is_its_python_twin(fusing_compiler, tmp_path):
    """A machine of its own (links A, D and E 1 cm longer): the library `gantrytau generate`
    compiles with $CC, and the one its CMake project builds with that compiler (the flags
    rendered into its CMakeLists.txt); the control, that project without -ffp-contract=off."""
    from gantrytau.machine.generate import generate_machine
    from gantrytau.kinematics.backends import python_solver
    from gantrytau.machine.folder import load_machine

    geometry_file = tmp_path / "longer.toml"
    geometry_file.write_text(DEFAULT_GEOMETRY_FILE.read_text().replace("length = 1.25", "length = 1.26"))
    out = tmp_path / "machine"
    generate_machine(geometry_file, out, fmus=False)
    machine = load_machine(out)
    twin, geometry_hash = python_solver(machine), machine.kernels.GEOMETRY_HASH
    assert geometry_hash != default_kernels.GEOMETRY_HASH

    generated = _load(out / "lib" / "libgantrytau.so", geometry_hash)
    assert _differences(generated, twin) == 0
    by_cmake = _load(_cmake_library(out, tmp_path / "build", fusing_compiler), geometry_hash)
    assert _differences(by_cmake, twin) == 0

    control = tmp_path / "control"
    shutil.copytree(out, control)
    cmake_lists = control / "CMakeLists.txt"
    text = cmake_lists.read_text()
    flags, unfused_flags = (f"set(GANTRYTAU_CFLAGS {' '.join(f for f in CFLAGS if f != leave_out)})"
                            for leave_out in (None, NO_CONTRACT))
    assert NO_CONTRACT in CFLAGS and text.count(flags) == 1
    cmake_lists.write_text(text.replace(flags, unfused_flags))
    unfused = _load(_cmake_library(control, tmp_path / "control-build", fusing_compiler), geometry_hash)
    assert _differences(unfused, twin) > POSES // 2
