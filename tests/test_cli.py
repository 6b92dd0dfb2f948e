"""The `gantrytau` command's contract: arguments, JSON shapes, CSV input, errors."""
import inspect
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import HOME
from gantrytau import cli
from gantrytau.cli.common import EXIT_NOT_SOLVED, UsageError
from gantrytau.core.errors import UserError
from gantrytau.path.program import PATHS


def run(*args, check=True):
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, args)], capture_output=True, text=True)
    if check:
        assert result.returncode == 0, result.stderr
    return result


@pytest.mark.parametrize("backend", ["c", "python"])
def test_ik_json(backend):
    out = json.loads(run("ik", *HOME, "--json", "--backend", backend).stdout)
    assert out["pose"] == list(HOME)
    assert out["status"] == "ok"
    (solution,) = out["solutions"]
    assert solution["mode"] == "000"
    assert solution["beta"] == pytest.approx(0.62850, abs=5e-6)
    assert len(solution["q"]) == 5


def test_ik_all_and_near_beta():
    out = json.loads(run("ik", *HOME, "--all", "--json").stdout)
    assert out["status"] == "ok" and len(out["solutions"]) == 16
    assert len({(s["mode"], s["beta"]) for s in out["solutions"]}) == 16
    assert all(-math.pi < s["beta"] <= math.pi for s in out["solutions"])
    # each one the API's, in its order, to the bit
    from gantrytau.kinematics.api import Kinematics

    api = Kinematics("c").ik(HOME, "000", all_solutions=True)
    assert [(s["mode"], s["beta"], s["q"]) for s in out["solutions"]] == [(s.mode, s.beta, list(s.q))
                                                                          for s in api.solutions]
    # the root near 2.7 is past the default limits' cones: the mechanism's IK alone (--no-limits)
    near = json.loads(run("ik", *HOME, "--near-beta", "2.7", "--mode", "001", "--no-limits", "--json").stdout)
    assert near["solutions"][0]["beta"] == pytest.approx(2.72841, abs=1e-4)


def test_negative_arguments_are_numbers():
    out = json.loads(run("ik", 1.2, 0.8, 1.0, -0.2, -0.1, "--json").stdout)
    assert out["status"] == "ok"


def test_ik_csv_input(tmp_path):
    path = tmp_path / "poses.csv"
    path.write_text("X,Y,Z,alpha,gamma\n0.6542,0.7964,1.0886,0,0\n0.6,3.0,1.0,0,0\nnan,0.8,1,0,0\n1.2,0.8,1.0,0.2,0.6\n")
    lines = [json.loads(line) for line in run("ik", "--input", path, "--json").stdout.splitlines()]
    assert [line["status"] for line in lines] == ["ok", "unreachable", "invalid_input", "ok"]
    assert lines[1]["solutions"] == [] and lines[1]["link"] == "D/E"
    # a bad row is its own error with its line number (was {"pose": [null, ...], ...}: NaN is no number)
    assert lines[2] == {"line": 4, "status": "invalid_input",
                        "error": "column 1 (X): 'nan' is not a number (decimal: -1.25, 3e-2)"}
    assert lines[3]["pose"] == [1.2, 0.8, 1.0, 0.2, 0.6]


def test_ik_csv_bad_header(tmp_path):
    path = tmp_path / "poses.csv"
    path.write_text("x,y,z\n1,2,3\n")
    result = run("ik", "--input", path, "--json", check=False)
    assert result.returncode == 2 and "header X,Y,Z,alpha,gamma" in result.stderr


def test_jacobian_json():
    out = json.loads(run("jacobian", *HOME, "--json").stdout)
    assert out["status"] == "ok"
    assert len(out["J5x5"]) == 5 and all(len(r) == 5 for r in out["J5x5"])
    assert len(out["J5x6"]) == 5 and all(len(r) == 6 for r in out["J5x6"])
    assert len(out["q"]) == 5 and out["beta"] == pytest.approx(0.6285, abs=1e-4)
    # the values themselves: the API's, to the bit (JSON writes a double's shortest repr)
    from gantrytau.kinematics.api import Kinematics

    api = Kinematics("c").jacobian(HOME, "000")
    assert (out["beta"], out["q"]) == (api.beta, list(api.q))
    assert out["J5x5"] == [list(r) for r in api.j5x5] and out["J5x6"] == [list(r) for r in api.j5x6]


def test_fk_json():
    ik = json.loads(run("ik", 1.2, 0.8, 1.0, 0.2, 0.6, "--json").stdout)["solutions"][0]
    out = json.loads(run("fk", *ik["q"], "--guess", 1.2, 0.8, 1.0, 0.2, ik["beta"], 0.6, "--json").stdout)
    assert out["status"] == "ok" and isinstance(out["iterations"], int)
    assert out["pose"] == pytest.approx([1.2, 0.8, 1.0, 0.2, ik["beta"], 0.6], abs=1e-10)


def test_usage_errors():
    assert run("ik", 1, 2, 3, check=False).returncode == 2
    result = run("ik", *HOME, "--mode", "0102", check=False)
    assert result.returncode == 2 and "mode must be three flags" in result.stderr


def test_demo_prints_the_seed_poses_and_plots_the_paths(tmp_path):
    out = run("demo", "--output", tmp_path).stdout
    assert "home pose" in out and "Simulation 1" in out and "Simulation 2" in out
    assert out.count("FK from these q: ok") == 3
    assert "-0.00000" not in out
    # MuJoCo's image needs headless OpenGL; without it the demo says so and writes none
    rendered = ["mujoco_home.png"] if "no MuJoCo image" not in out else []
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["cosim_long_path.csv", "cosim_long_path.png",
                                                                "long_path.csv", "long_path.png", "robot_simulation1.png",
                                                                "robot_simulation2.png", "short_path.csv",
                                                                "short_path.gif", "short_path.png", *rendered])
    assert "long_path.toml: FMI 2, feed-forward 1, step 0.001 s: max TCP error" in out


def test_cosim_json_and_csv(tmp_path):
    out = tmp_path / "cosim.csv"
    result = run("cosim", "--step", "0.01", "--json", "--csv", out)
    summary = json.loads(result.stdout)
    assert set(summary) == {"max_tcp_error_m", "rms_tcp_error_m", "sim_time_s", "wall_time_s", "realtime_factor"}
    assert summary["sim_time_s"] == pytest.approx(85.1) and summary["max_tcp_error_m"] < 1e-4
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "tcp_error" in header and "q_error5" in header and "tcp_ref_X" in header


@pytest.mark.parametrize("content, reason", [("colour = 1\n", "colour: unknown key"),
                                             (None, "cannot read geometry file")])
def test_bad_geometry_file_is_a_user_error_and_nothing_written(tmp_path, content, reason):
    geometry = tmp_path / "my_geometry.toml"
    if content is not None:
        geometry.write_text(content)
    out = tmp_path / "out"
    result = run("regenerate", "--geometry", geometry, "--output", out, check=False)
    assert result.returncode == 2
    assert result.stderr.startswith("gantrytau regenerate: ") and "Traceback" not in result.stderr
    assert "my_geometry.toml" in result.stderr and reason in result.stderr
    assert not out.exists()


def test_usage_errors_are_user_errors():
    assert issubclass(UsageError, UserError)
    assert cli.main(["fk", "1", "2"]) == 2


@pytest.mark.parametrize("bug", [RuntimeError("a bug"), ValueError("a bug")])
def test_an_internal_error_is_not_reported_as_a_usage_error(monkeypatch, capsys, bug):
    def broken_planner(*args, **kwargs):
        raise bug

    monkeypatch.setattr("gantrytau.path.check.make_trajectory", broken_planner)
    with pytest.raises(type(bug), match="a bug"):
        cli.main(["plan", str(PATHS / "short_path.toml")])
    assert "gantrytau plan:" not in capsys.readouterr().err


def test_the_demo_calls_plain_functions_not_commands():
    # argparse builds the only Namespace objects; the demo calls plan_and_check and cosimulate_path
    from gantrytau.cli import common, kinematics, paths, pictures, pipeline, studies

    for module in (cli, common, kinematics, paths, pictures, pipeline, studies):
        assert "Namespace(" not in inspect.getsource(module), module.__name__


def test_cosim_bad_step_is_a_user_error():
    # needs gantrytau/fmu/master.py to raise UserError for a bad step
    result = run("cosim", "--step", "0", check=False)
    assert result.returncode == 2
    assert result.stderr.startswith("gantrytau cosim: ") and "step" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_single_pose_without_a_solution_exits_3_with_its_result():
    # 1 is a path refused by its pre-flight, 2 a user error: 3 is "this one pose has no solution"
    result = run("ik", 0.6, 3.0, 1.0, 0, 0, "--json", check=False)
    assert result.returncode == EXIT_NOT_SOLVED == 3 and result.stderr == ""
    assert json.loads(result.stdout)["status"] == "unreachable"
    text = run("ik", 0.6, 3.0, 1.0, 0, 0, check=False)
    assert text.returncode == 3 and text.stdout == "pose (0.6, 3, 1, 0, 0): unreachable (link D/E)\n"
    assert run("jacobian", 0.6, 3.0, 1.0, 0, 0, "--json", check=False).returncode == 3
    assert json.loads(run("fk", 0, 0, 0, 0, 0, "--json", check=False).stdout)["status"] == "not_converged"
    assert run("fk", 0, 0, 0, 0, 0, check=False).returncode == 3
    assert run("ik", *HOME).returncode == 0


def test_ik_input_exits_0_whatever_its_rows(tmp_path):
    path = tmp_path / "poses.csv"
    path.write_text("X,Y,Z,alpha,gamma\n0.6,3.0,1.0,0,0\nbad\n")
    result = run("ik", "--input", path, "--json")
    assert [json.loads(line)["status"] for line in result.stdout.splitlines()] == ["unreachable", "invalid_input"]


@pytest.mark.parametrize("value", ["nan", "inf", "+Infinity", "1_0", "0x10", "1e999", "", "1.2.3", "\u0661"])
def test_numbers_on_the_command_line_are_strict(value):
    result = run("ik", value, 0.8, 1.0, 0, 0, check=False)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "gantrytau ik: error: argument X Y Z ALPHA GAMMA: " in result.stderr
    assert "is not a number" in result.stderr or "out of range" in result.stderr


def test_negative_numbers_with_an_exponent_are_values_not_options():
    out = json.loads(run("ik", 1.2, 0.8, 1.0, "-2e-1", "-1E-1", "--json").stdout)
    assert out["pose"] == [1.2, 0.8, 1.0, -0.2, -0.1] and out["status"] == "ok"
    assert run("plan", PATHS / "short_path.toml", "--dt", "nan", check=False).returncode == 2


def test_demo_output_that_is_no_folder_is_a_user_error(tmp_path):
    target = tmp_path / "a_file"
    target.write_text("mine")
    result = run("demo", "--output", target, check=False)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr == f"gantrytau demo: --output {target}: not a folder\n"
    result = run("demo", "--output", "/proc/x", check=False)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith("gantrytau demo: --output /proc/x: cannot make the folder (")


def test_version():
    from gantrytau import __version__

    result = run("--version")
    assert result.stdout.strip() == f"gantrytau {__version__}" and __version__[0].isdigit()


def test_a_missing_compiler_is_a_user_error_that_says_what_to_install(tmp_path, monkeypatch):
    from gantrytau.kinematics import c_backend
    from gantrytau.core.compiler import CompilerMissing

    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with pytest.raises(CompilerMissing, match="needs a C99 compiler.*install gcc.*--backend python"):
        c_backend.build_library(tmp_path / "lib")  # an empty folder: no library to fall back on
    assert not any((tmp_path / "lib").iterdir())  # not even a temporary left behind


def test_a_cache_that_cannot_be_written_is_a_user_error_naming_it(tmp_path, monkeypatch):
    from gantrytau.kinematics import c_backend
    from gantrytau.core.errors import UserError

    blocked = tmp_path / "not-a-folder"
    blocked.write_text("")
    with pytest.raises(UserError, match="cannot be written.*GANTRYTAU_CACHE"):
        c_backend.build_library(blocked / "lib")


def test_a_closed_pipe_ends_the_command_quietly(tmp_path):
    """`gantrytau ik --input BIG.csv | head -c 10`: the reader leaves after 10 bytes of well over a
    pipe's buffer; the command stops at once with the status a shell gives a tool SIGPIPE ended
    (128 + 13), and nothing on stderr (it was a BrokenPipeError traceback)."""
    poses = tmp_path / "poses.csv"
    poses.write_text("X,Y,Z,alpha,gamma\n" + "1.2,0.8,1.0,0,0\n" * 4000)
    command = subprocess.Popen([sys.executable, "-m", "gantrytau.cli", "ik", "--input", str(poses), "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert len(command.stdout.read(10)) == 10
    command.stdout.close()
    _, stderr = command.communicate(timeout=120)
    assert (command.returncode, stderr.decode()) == (cli.EXIT_BROKEN_PIPE, "") == (141, "")


def test_the_machine_option_goes_before_or_after_the_subcommand(tmp_path):
    missing = tmp_path / "no-such-machine"
    before = run("--machine", missing, "info", check=False)
    after = run("info", "--machine", missing, check=False)
    assert before.returncode == after.returncode == 2
    assert before.stderr == after.stderr and f"--machine {missing}: no such folder" in after.stderr
    # after the subcommand it wins over the one before it
    both = run("--machine", HOME[0], "info", "--machine", missing, check=False)
    assert both.stderr == after.stderr


def _subcommands():
    import argparse

    parser = cli.build_parser()
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_every_option_says_what_it_does():
    missing = [(name, action.option_strings) for name, command in _subcommands().items()
               for action in command._actions if action.option_strings and not action.help]
    assert missing == []


def test_the_same_thing_has_the_same_option_in_every_command():
    """--out names what a command writes (--output stays, an alias); every command that writes or
    reports something has --json."""
    for name, command in _subcommands().items():
        options = {o for a in command._actions for o in a.option_strings}
        assert "--output" not in options or "--out" in options, name
        if name not in ("animate", "verify-mujoco", "demo", "sweep"):
            assert "--json" in options or name in ("demo",), name
    assert run("regenerate", "--help").stdout.count("--out") >= 1


def test_fk_guess_shows_its_values_once():
    usage = run("fk", "--help").stdout
    assert "--guess V [V ...]" in usage and usage.count("ALPHA BETA GAMMA") == 1


def test_plan_json_and_the_files_it_wrote(tmp_path):
    csv_file, plot = tmp_path / "short.csv", tmp_path / "short.png"
    out = json.loads(run("plan", PATHS / "short_path.toml", "--dt", "0.05", "--csv", csv_file, "--plot", plot,
                         "--json").stdout)
    assert out["ok"] is True and out["path"] == "short_path.toml" and out["wrote"] == [str(csv_file), str(plot)]
    assert out["samples"] == len(csv_file.read_text().splitlines()) - 1 and out["dt_s"] == 0.05
    assert len(out["peak_speeds_m_s"]) == len(out["speed_limits_m_s"]) == 5 and math.isfinite(out["total_time_s"])
    text = run("plan", PATHS / "short_path.toml", "--dt", "0.05", "--csv", csv_file).stdout
    assert f"wrote {csv_file}" in text and "total time" in text


def test_mjcf_json_and_regenerate_out(tmp_path):
    out = json.loads(run("mjcf", "--out", tmp_path / "robot.xml", "--json").stdout)
    assert out == {"wrote": str(tmp_path / "robot.xml")} and (tmp_path / "robot.xml").stat().st_size > 1000
    refused = run("regenerate", "--out", tmp_path / "robot.xml", check=False)
    assert refused.returncode == 2 and f"--output {tmp_path / 'robot.xml'}: not a folder" in refused.stderr


def test_a_cosimulation_that_misses_by_far_says_so():
    result = run("cosim", "--param", "Kv=0.5", "--feedforward", "0", "--step", "0.01", check=False)
    assert result.returncode == 0
    assert "warning: the TCP strays" in result.stderr and "mm from the path" in result.stderr
    assert "warning" not in run("cosim", "--step", "0.01").stderr


def test_ik_all_shows_the_usable_solutions_first():
    pose = ("1.2", "0.8", "1.0", "0.2", "0.6")   # seed Simulation 2: 16 solutions, one usable
    lines = run("ik", *pose, "--all").stdout.splitlines()[1:]
    solutions = json.loads(run("ik", *pose, "--all", "--json").stdout)["solutions"]
    usable = [s for s in solutions if s.get("limit") is None]
    assert len(lines) == len(solutions) == 16 and len(usable) == 1
    assert "past" not in lines[0] and all("past" in line for line in lines[1:])
    assert f"beta={usable[0]['beta']:+.6f}" in lines[0] and f"mode {usable[0]['mode']}" in lines[0]
    # the JSON keeps the API's order: the usable one is not first there
    assert solutions[0].get("limit") is not None


def _run_in(folder, *args):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=folder)


def test_shipped_paths_and_the_default_geometry_by_name(tmp_path):
    """From a folder that holds none of them, as a user of the installed wheel is."""
    for name in ("short_path", "long_path.toml"):
        result = _run_in(tmp_path, "plan", name, "--dt", "0.1", "--json")
        assert result.returncode == 0, result.stderr
        assert json.loads(result.stdout)["path"] == (PATHS / f"{name.removesuffix('.toml')}.toml").name
    missing = _run_in(tmp_path, "plan", "no_such_path")
    assert missing.returncode == 2 and "no_such_path" in missing.stderr
    from gantrytau.cli.common import geometry_argument
    from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE

    assert geometry_argument("default") == str(DEFAULT_GEOMETRY_FILE) == geometry_argument("gantry_tau_default")
    assert geometry_argument(str(tmp_path / "mine.toml")) == str(tmp_path / "mine.toml")


def test_the_python_api_takes_the_same_shipped_names(tmp_path, monkeypatch):
    """plan_and_check("short_path"), load_geometry("default") and load_drive_train("default") from
    a folder that holds none of them; a file of that name in the folder is the user's, and wins."""
    from gantrytau import plan_and_check
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE, load_drive_train
    from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry
    from gantrytau.path.program import load_path_program

    monkeypatch.chdir(tmp_path)
    assert plan_and_check("short_path", dt=0.1).program == load_path_program(PATHS / "short_path.toml")
    assert load_path_program("long_path.toml") == load_path_program(PATHS / "long_path.toml")
    assert load_geometry("default") == load_geometry(DEFAULT_GEOMETRY_FILE) == load_geometry("gantry_tau_default")
    assert load_drive_train("default") == load_drive_train(DEFAULT_DRIVE_TRAIN_FILE)
    (tmp_path / "default").write_text("not = [a geometry")
    with pytest.raises(Exception, match="default"):
        load_geometry("default")
    with pytest.raises(Exception, match="no_such_path"):
        load_path_program("no_such_path")


def test_init_writes_editable_copies_and_keeps_what_is_there(tmp_path):
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
    from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry

    folder = tmp_path / "mine"
    out = json.loads(_run_in(tmp_path, "init", folder, "--json").stdout)
    assert sorted(Path(f).name for f in out["wrote"]) == ["drive_train.toml", "geometry.toml", "long_path.toml",
                                                          "short_path.toml"]
    assert (folder / "geometry.toml").read_text() == DEFAULT_GEOMETRY_FILE.read_text()
    assert (folder / "drive_train.toml").read_text() == DEFAULT_DRIVE_TRAIN_FILE.read_text()
    assert load_geometry(folder / "geometry.toml").content_hash() == load_geometry(DEFAULT_GEOMETRY_FILE).content_hash()
    (folder / "geometry.toml").write_text("# my edits\n")
    again = _run_in(tmp_path, "init", folder)
    assert again.returncode == 2 and "geometry.toml" in again.stderr and "--force" in again.stderr
    assert (folder / "geometry.toml").read_text() == "# my edits\n"
    assert _run_in(tmp_path, "init", folder, "--force").returncode == 0
    assert (folder / "geometry.toml").read_text() == DEFAULT_GEOMETRY_FILE.read_text()


def test_ik_input_streams_from_a_pipe_one_answer_per_line_as_it_comes():
    """A producer that writes a line and waits for its answer before the next (the pipe stays
    open throughout): each answer must come out before the next line goes in."""
    command = subprocess.Popen([sys.executable, "-m", "gantrytau.cli", "ik", "--input", "-", "--json"],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        command.stdin.write("X,Y,Z,alpha,gamma\n")
        for line, pose in enumerate([HOME, (1.2, 0.8, 1.0, 0.0, 0.0), "not,a,pose", (1.2, 0.8, 1.0, 0.2, 0.6)],
                                    start=2):
            command.stdin.write((pose if isinstance(pose, str) else ",".join(map(str, pose))) + "\n")
            command.stdin.flush()
            answer = json.loads(command.stdout.readline())
            assert answer["line"] == line
            assert answer["status"] == ("invalid_input" if isinstance(pose, str) else "ok"), answer
        command.stdin.close()
        assert command.wait(timeout=60) == 0 and command.stdout.read() == ""
    finally:
        command.kill()
