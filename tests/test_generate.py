"""`gantrytau generate`: a machine folder for a changed geometry builds with CMake, installs a
CMake package and a pkg-config file that a C program links against, and its IK is the model
of that geometry (the SymPy kernels and the independent link lengths)."""
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import kernel_expressions as sympy_kernels
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry

from conftest import ReferenceModel

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("pkg-config") is None,
                                reason="needs cmake and pkg-config")

HOME = (0.6542, 0.7964, 1.0886, 0.0, 0.0)
CONSUMER = Path(__file__).resolve().parent.parent / "packaging" / "consumer"   # main.c, CMakeLists.txt


def run(*command, **options):
    return subprocess.run(list(map(str, command)), check=True, capture_output=True, text=True, **options)


@pytest.fixture(scope="module")
def machine(tmp_path_factory):
    """A geometry with links A, D and E 1 cm longer, generated, built and installed."""
    folder = tmp_path_factory.mktemp("machine")
    geometry_file = folder / "longer.toml"
    geometry_file.write_text(DEFAULT_GEOMETRY_FILE.read_text().replace("length = 1.25", "length = 1.26"))
    out, prefix = folder / "machine", folder / "prefix"
    generated = run(sys.executable, "-m", "gantrytau.cli", "generate", "--geometry", geometry_file, "--out", out, "--json")
    summary = json.loads(generated.stdout)
    run("cmake", "-S", out, "-B", folder / "build", "-DCMAKE_BUILD_TYPE=Release")
    run("cmake", "--build", folder / "build")
    run("cmake", "--install", folder / "build", "--prefix", prefix)
    return {"folder": folder, "out": out, "prefix": prefix, "geometry": load_geometry(geometry_file), "summary": summary,
            "progress": generated.stderr}


def test_generate_says_each_step_as_it_starts(machine):
    steps = [line for line in machine["progress"].splitlines() if line.startswith("gantrytau generate: ")]
    assert [s.split(": ", 1)[1].split()[0] for s in steps] == ["deriving", "compiling", "building"], steps


def test_generate_json_says_what_it_wrote(machine):
    summary, manifest = machine["summary"], json.loads((machine["out"] / "manifest.json").read_text())
    assert set(summary) == {"out", "geometry_file", "geometry_hash", "files", "toolchain"}
    assert summary["out"] == str(machine["out"]) and summary["geometry_hash"] == machine["geometry"].content_hash()
    assert summary["files"] == sorted(manifest["files"]) and "src/gantrytau.c" in summary["files"]
    assert summary["toolchain"] == manifest["toolchain"] and summary["geometry_file"] == manifest["geometry_file"]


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
    assert manifest["format"] == "gantrytau-machine 2"
    assert manifest["geometry_hash"] == machine["geometry"].content_hash()
    assert set(manifest["op_counts"]) == {"w_poly_coefficients", "arm3_coefficients", "arm3_equations", "actuators",
                                          "jacobians", "constraints", "constraints_dq", "link_velocities", "joints"}
    for name in ("include/gantrytau.h", "src/gantrytau.c", "CMakeLists.txt", "lib/libgantrytau.so", "geometry.toml"):
        assert name in manifest["files"]
    import hashlib
    for name, digest in manifest["files"].items():
        assert hashlib.sha256((machine["out"] / name).read_bytes()).hexdigest() == digest, name


def test_a_program_built_with_find_package_solves_that_geometry(machine):
    build = machine["folder"] / "consumer"
    run("cmake", "-S", CONSUMER, "-B", build, f"-DCMAKE_PREFIX_PATH={machine['prefix']}")
    run("cmake", "--build", build)
    status, geometry_hash, beta, q = _solution(run(build / "consumer").stdout)
    assert status == "ok" and geometry_hash == machine["geometry"].content_hash()
    _check_against_the_model(machine["geometry"], beta, q)


def test_a_program_built_with_pkg_config_solves_that_geometry(machine, tmp_path):
    environment = {"PKG_CONFIG_PATH": str(machine["prefix"] / "lib" / "pkgconfig"), "PATH": "/usr/bin:/bin"}
    flags = run("pkg-config", "--cflags", "--libs", "--static", "gantrytau", env=environment).stdout.split()
    run("gcc", "-std=c99", CONSUMER / "main.c", *flags, "-o", tmp_path / "program",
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


# ---------------------------------------------------------------- using the folder: --machine

def _cli(*arguments, **options):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, arguments)], capture_output=True,
                          text=True, **options)


def test_the_folder_holds_four_fmus_that_start_at_its_home_pose(machine):
    """q_start (plant) and q_meas (controller) start at this geometry's home IK, not the default's."""
    from fmpy import read_model_description

    from gantrytau.kinematics.api import Kinematics

    home = Kinematics("python", machine=machine["out"]).ik(HOME).solutions[0].q
    default_home = Kinematics("python").ik(HOME).solutions[0].q
    assert max(abs(a - b) for a, b in zip(home, default_home)) > 1e-3
    for model, start in (("GantryTauPlant", "q_start"), ("GantryTauController", "q_meas")):
        for fmi in (2, 3):
            fmu = machine["out"] / "fmu" / f"{model}-fmi{fmi}.fmu"
            starts = {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
                      if v.name.startswith(start)}
            assert [starts[f"{start}[{i}]"] for i in range(1, 6)] == list(home), (model, fmi)


def test_the_folder_holds_the_dynamic_plant_built_for_its_geometry(machine):
    """The dynamic plant's two FMUs (issue 29) beside the four: q_start at this geometry's home IK,
    and its mechanism is this geometry's (FK of q_start, the tcp output, is the home pose)."""
    from fmpy import read_model_description, simulate_fmu

    from gantrytau.kinematics.api import Kinematics

    home = Kinematics("python", machine=machine["out"]).ik(HOME).solutions[0].q
    for fmi in (2, 3):
        fmu = machine["out"] / "fmu" / f"GantryTauDynamicPlant-fmi{fmi}.fmu"
        starts = {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
                  if v.name.startswith("q_start")}
        assert [starts[f"q_start[{i}]"] for i in range(1, 6)] == list(home), fmi
        result = simulate_fmu(str(fmu), stop_time=0.002, step_size=0.001, output=[f"tcp[{i}]" for i in (1, 2, 3)])
        assert max(abs(result[f"tcp[{i + 1}]"][0] - HOME[i]) for i in range(3)) < 1e-9


def test_a_cosimulation_of_the_folder_starts_at_its_home_pose_and_follows_the_path(machine):
    from gantrytau.fmu.master import cosimulate

    result = cosimulate(folder=machine["out"] / "fmu", machine=machine["out"], stop_time=0.2)
    first = result.data[0]
    tcp = first[result.columns.index("tcp_X"):result.columns.index("tcp_X") + 3]
    assert max(abs(a - b) for a, b in zip(tcp, HOME[:3])) < 1e-9  # the plant's FK of its q_start
    assert result.final_status == (0, 0) and float(result.data[:, result.columns.index("tcp_error")].max()) < 1e-3


def test_every_command_runs_on_the_folder_with_both_backends(machine):
    out = machine["out"]
    answers = {}
    for backend in ("c", "python"):
        result = _cli("--machine", out, "ik", *HOME, "--json", "--backend", backend)
        assert result.returncode == 0, result.stderr
        answers[backend] = json.loads(result.stdout)["solutions"][0]
    assert answers["c"]["beta"] == pytest.approx(answers["python"]["beta"], abs=1e-12)
    _check_against_the_model(machine["geometry"], answers["c"]["beta"], answers["c"]["q"])
    default = json.loads(_cli("ik", *HOME, "--json").stdout)["solutions"][0]
    assert max(abs(a - b) for a, b in zip(answers["c"]["q"], default["q"])) > 1e-3
    fk = _cli("--machine", out, "fk", *answers["c"]["q"], "--json")
    assert fk.returncode == 0 and max(abs(a - b) for a, b in zip(json.loads(fk.stdout)["pose"][:3], HOME[:3])) < 1e-9
    jacobian = _cli("--machine", out, "jacobian", *HOME, "--json")
    assert jacobian.returncode == 0 and json.loads(jacobian.stdout)["status"] == "ok"
    plan = _cli("--machine", out, "plan", ROOT_PATHS / "short_path.toml")
    assert plan.returncode == 0, plan.stderr


ROOT_PATHS = Path(__file__).resolve().parent.parent / "paths"


@pytest.mark.parametrize("change", ["edit a source", "edit a part", "edit the geometry", "delete the library",
                                    "add a file"])
def test_a_folder_that_does_not_match_its_manifest_is_refused_naming_the_file(machine, tmp_path, change):
    from gantrytau.kinematics.api import Kinematics
    from gantrytau.machine.machine import MachineFolderError

    out = tmp_path / "machine"
    shutil.copytree(machine["out"], out)
    named = {"edit a source": "src/gantrytau.c", "edit a part": "src/gantrytau_roots.inc",
             "edit the geometry": "geometry.toml",
             "delete the library": "lib/libgantrytau.so", "add a file": "src/extra.c"}[change]
    if change == "delete the library":
        (out / named).unlink()
    elif change == "add a file":
        (out / named).write_text("int extra;\n")
    else:
        with open(out / named, "a") as handle:
            handle.write("\n")
    result = _cli("--machine", out, "ik", *HOME)
    assert result.returncode == 2 and "do not match its manifest.json" in result.stderr and named in result.stderr
    with pytest.raises(MachineFolderError, match=named.replace(".", r"\.")):
        Kinematics("c", machine=out)


def test_a_folder_of_an_older_format_is_refused_with_what_to_do(machine, tmp_path):
    """A format-1 folder's arm-3 kernels take links D and E at q3 = 0, which this solver would
    misread (q3 off by X): it is refused, naming both formats and the command to run."""
    from gantrytau.kinematics.api import Kinematics
    from gantrytau.machine.machine import MachineFolderError

    out = tmp_path / "machine"
    shutil.copytree(machine["out"], out)
    manifest = json.loads((out / "manifest.json").read_text())
    (out / "manifest.json").write_text(json.dumps({**manifest, "format": "gantrytau-machine 1"}))
    result = _cli("--machine", out, "ik", *HOME)
    assert result.returncode == 2 and "'gantrytau-machine 1'" in result.stderr and "gantrytau generate" in result.stderr
    with pytest.raises(MachineFolderError, match="gantrytau-machine 2"):
        Kinematics("c", machine=out)


def test_a_missing_or_foreign_folder_is_refused_with_what_to_do(tmp_path):
    missing = _cli("--machine", tmp_path / "nowhere", "ik", *HOME)
    assert missing.returncode == 2 and "no such folder" in missing.stderr and "gantrytau generate" in missing.stderr
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("not a machine")
    result = _cli("--machine", foreign, "cosim", "--json")
    assert result.returncode == 2 and "not a machine folder (no manifest.json)" in result.stderr
    assert "Traceback" not in missing.stderr + result.stderr


def test_the_folder_library_solves_batches_as_its_single_poses(machine):
    import numpy as np

    from gantrytau.kinematics.api import Kinematics

    kinematics = Kinematics("c", machine=machine["out"])
    poses = np.array([HOME, (0.9, 0.8, 1.0, 0.1, -0.1), (1.2, 0.75, 0.9, 0.0, 0.2)])
    batch = kinematics.ik_batch(poses, threads=2)
    for i, pose in enumerate(poses):
        single = kinematics.ik(pose).solutions[0]
        assert (batch.beta[i], tuple(batch.q[i])) == (single.beta, single.q)
    _check_against_the_model(machine["geometry"], batch.beta[0], list(batch.q[0]))


def test_a_folder_generated_again_in_place_serves_its_new_library_in_the_same_process(machine, tmp_path):
    """The dynamic loader keeps a path it has loaded: the folder's library is loaded through a
    link named by its content, so the second geometry's answers are the second geometry's."""
    from gantrytau.kinematics.api import Kinematics
    from gantrytau.machine.generate import generate_machine

    # the first geometry's folder is the module's (links 1.26 m), copied: one generation fewer
    out, answers = tmp_path / "machine", []
    shutil.copytree(machine["out"], out)
    for length in ("1.26", "1.27"):
        if length != "1.26":
            geometry_file = tmp_path / f"links_{length}.toml"
            geometry_file.write_text(DEFAULT_GEOMETRY_FILE.read_text().replace("length = 1.25", f"length = {length}"))
            generate_machine(geometry_file, out, fmus=False)  # the library is the point here
        answers.append(Kinematics("c", machine=out).ik(HOME).solutions[0].q)
        assert Kinematics("python", machine=out).ik(HOME).solutions[0].q == pytest.approx(answers[-1], abs=1e-12)
    assert max(abs(a - b) for a, b in zip(*answers)) > 1e-3


def test_a_folder_runs_when_the_cache_cannot_be_written(machine, tmp_path):
    """A read-only home (the cache path is a file here) still runs a machine folder."""
    blocked = tmp_path / "not-a-folder"
    blocked.write_text("")
    result = _cli("--machine", machine["out"], "ik", *HOME, "--json",
                  env=dict(__import__("os").environ, GANTRYTAU_CACHE=str(blocked)))
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["status"] == "ok"
