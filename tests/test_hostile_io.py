"""Hostile input and output: CSVs of poses, path programs, TOML files and output paths that are
malformed, huge, badly encoded or interrupted never end in a traceback; each bad CSV line is its
own error with its line number, and memory stays bounded.

The property tests (`@pytest.mark.property`) run a short deterministic profile by default and a
long one with `make property` (tests/conftest.py)."""
import inspect
import io
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections import deque
from pathlib import Path

import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from gantrytau.cli.common import dump
from gantrytau.core.numbers import NUMBER
from gantrytau.kinematics import pose_csv
from gantrytau.path.check import plan_and_check
from gantrytau.kinematics.api import STATUS_NAMES, Kinematics
from gantrytau.core.errors import UserError
from gantrytau.core.files import STALE_TEMPORARY_SECONDS, remove_stale_temporaries, temporary_pattern, write_atomically
from gantrytau.path.program import (BOUNDS, COLUMNS, MAX_POINTS, PATHS, PathProgramError, load_path_program,
                                    path_program_from_dict)
from gantrytau.path.planner import make_trajectory
from gantrytau.path.preflight import MAX_SAMPLES, sample_count
from gantrytau.core.toml_files import read_toml

HEADER = b"X,Y,Z,alpha,gamma\n"
GOOD = b"0.6542,0.7964,1.0886,0,0"
KINEMATICS = Kinematics("c")


def run(*args):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, args)], capture_output=True, text=True)


def rows_of(data: bytes):
    return list(pose_csv.read_poses(io.BytesIO(data)))


# ---------------------------------------------------------------------------------------------
# CSV of poses: streaming and bounded memory (reproducers 4 and 5)

class EndlessCsv(io.RawIOBase):
    """A CSV of poses that never ends, served one line per read; counts the lines served."""

    def __init__(self):
        self.served = 0

    def readable(self):
        return True

    def readinto(self, buffer):
        line = HEADER if self.served == 0 else GOOD + b"\n"
        self.served += 1
        buffer[:len(line)] = line
        return len(line)


def test_the_reader_is_a_generator_that_yields_the_first_row_before_reading_the_rest():
    assert inspect.isgeneratorfunction(pose_csv.read_poses)
    source = EndlessCsv()
    rows = pose_csv.read_poses(io.BufferedReader(source))
    assert source.served == 0  # nothing read before the first row is asked for
    first = next(rows)
    assert first == pose_csv.PoseRow(2, (0.6542, 0.7964, 1.0886, 0.0, 0.0)) and source.served <= 3
    assert [row.line for row in itertools.islice(rows, 1000)] == list(range(3, 1003))
    assert source.served <= 1003  # it never reads ahead more than a line or so


def _write_lines(path, count):
    with open(path, "wb") as handle:
        handle.write(HEADER)
        for i in range(count):
            handle.write(b"%.6f,0.7964,1.0886,0,0\n" % (0.6 + 1e-6 * i) if i % 1000 else b"bad,line\n")


def test_reading_takes_constant_memory(tmp_path):
    path = tmp_path / "poses.csv"
    _write_lines(path, 20_000)
    tracemalloc.start()  # it slows every allocation down about 15 times: 20,000 lines here, 200,000 below
    try:
        tail = deque(pose_csv.read_poses(path), maxlen=1)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert tail[0].line == 20_001 and tail[0].pose is not None
    assert peak < 200_000, f"peak {peak} bytes"  # the whole file read at once was about 8 MB


def test_reading_200k_lines_grows_no_memory(tmp_path):
    path = tmp_path / "poses.csv"
    _write_lines(path, 200_000)
    script = (
        "import resource, sys\n"
        "from collections import deque\n"
        "from gantrytau.kinematics.pose_csv import read_poses\n"
        "peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"  # KiB on Linux
        "rows = read_poses(sys.argv[1])\n"
        "deque((next(rows) for _ in range(1000)), maxlen=1)\n"
        "before = peak()\n"
        "last = deque(rows, maxlen=1)[0]\n"
        "print(last.line, peak() - before)\n")
    out = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True, check=True).stdout
    line, growth = map(int, out.split())
    assert line == 200_001
    assert growth < 4096, f"grew {growth} KiB"  # the whole file read at once grew about 80 MB


def test_solving_a_csv_takes_constant_memory(tmp_path):
    path = tmp_path / "poses.csv"
    path.write_bytes(HEADER + b"".join(b"%.5f,0.8,1.0,0.1,0.1\n" % (0.6 + 1e-5 * i) for i in range(5_000)))
    tracemalloc.start()
    try:
        last = deque(pose_csv.ik_rows(path, KINEMATICS), maxlen=1)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert last[0][0].line == 5_001 and last[0][1].status == "ok"
    assert peak < 1_000_000, f"peak {peak} bytes"


@pytest.mark.parametrize("size", [200_000, 3 * (1 << 16) + 7])
def test_a_huge_field_is_that_lines_error(size):
    data = HEADER + b"0.6542," + b"7" * size + b",1.0886,0,0\n" + GOOD + b"\n"
    bad, good = rows_of(data)
    assert bad.line == 2 and bad.pose is None
    assert bad.error == (f"column 2 (Y): {size} bytes, too long to be a number "
                         "(at most 100 characters with the spaces around it)")
    assert good == pose_csv.PoseRow(3, (0.6542, 0.7964, 1.0886, 0.0, 0.0))


def test_a_huge_line_without_an_end_and_a_line_of_a_million_commas():
    (row,) = rows_of(HEADER + b"1" * 5_000_000)
    assert row.line == 2 and "column 1" not in row.error and "got 1" in row.error
    commas, good = rows_of(HEADER + b"," * 1_000_000 + b"\n" + GOOD)
    assert commas.error == "expected 5 values X,Y,Z,alpha,gamma, got 1000001"
    assert good.line == 3 and good.pose is not None


def test_a_value_of_100_characters_is_a_number_and_101_is_not():
    digits = "0." + "1" * 98
    rows = rows_of(HEADER + f"{digits},0.8,1,0,0\n{digits}1,0.8,1,0,0\n".encode())
    assert rows[0].pose[0] == float(digits)
    assert rows[1].error.startswith("column 1 (X): 101 bytes, too long to be a number")


# ---------------------------------------------------------------------------------------------
# CSV of poses: bad lines named (reproducers 6, 7, 8)

BAD_LINES = [
    (b"", "empty line"),
    (b"   \t ", "empty line"),
    (b"0.65_42,0.7964,1.0886,0,0", "column 1 (X): '0.65_42' is not a number"),
    (b"0.6542,0.7964,1.0886,nan,0", "column 4 (alpha): 'nan' is not a number"),
    (b"0.6542,0.7964,1.0886,0,-inf", "column 5 (gamma): '-inf' is not a number"),
    (b"0.6542,1e999,1.0886,0,0", "column 2 (Y): '1e999' is out of range"),
    (b"0x1p-1,0.7964,1.0886,0,0", "column 1 (X): '0x1p-1' is not a number"),
    ("\u0661,0.7964,1.0886,0,0".encode(), r"column 1 (X): '\u0661' is not a number"),  # an Arabic-Indic one
    ("\uff11,0.7964,1.0886,0,0".encode(), r"column 1 (X): '\uff11' is not a number"),  # a full-width one
    (b'"0.6542",0.7964,1.0886,0,0', "column 1 (X): '\"0.6542\"' is not a number"),
    (b"0.6542,,1.0886,0,0", "column 2 (Y): empty"),
    (b"0.6542,0.7964,1.0886,0", "expected 5 values X,Y,Z,alpha,gamma, got 4"),
    (b"0.6542,0.7964,1.0886,0,0,0", "expected 5 values X,Y,Z,alpha,gamma, got 6"),
    (b"0.6542;0.7964;1.0886;0;0", "expected 5 values X,Y,Z,alpha,gamma, got 1"),
    (b"0.6542,0.7964,1.0886,0,0\xff", "column 5 (gamma): not valid UTF-8 (byte 0xff)"),
    (b"0.6542,\xc3(,1.0886,0,0", "column 2 (Y): not valid UTF-8 (byte 0xc3)"),
    (b"1 2,0.7964,1.0886,0,0", "column 1 (X): '1 2' is not a number"),
    (b"\x00,0.7964,1.0886,0,0", r"column 1 (X): '\x00' is not a number"),
]


@pytest.mark.parametrize("line, error", BAD_LINES)
def test_a_bad_line_is_an_error_naming_its_line_and_column_and_the_run_goes_on(line, error):
    first, bad, last = rows_of(HEADER + GOOD + b"\n" + line + b"\n" + GOOD + b"\n")
    assert first.line == 2 and first.pose is not None
    assert bad.line == 3 and bad.pose is None and bad.error.startswith(error), bad.error
    assert last.line == 4 and last.pose == first.pose


GOOD_LINES = [
    (b" 0.6542 ,\t0.7964, 1.0886 ,0,0 ", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),
    (b"+.5,5.,-1E-3,1e+2,-0", (0.5, 5.0, -0.001, 100.0, -0.0)),
    (b"0.6542,0.7964,1.0886,0,0\r", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),   # CRLF
    (b"1e-400,2,3,4,5", (0.0, 2.0, 3.0, 4.0, 5.0)),                       # underflows to 0: finite
]


@pytest.mark.parametrize("line, pose", GOOD_LINES)
def test_numbers_that_are_allowed(line, pose):
    (row,) = rows_of(HEADER + line + b"\n")
    assert row == pose_csv.PoseRow(2, pose)


def test_a_utf8_byte_order_mark_is_accepted_and_crlf_and_no_final_newline_too():
    rows = rows_of(b"\xef\xbb\xbfX,Y,Z,alpha,gamma\r\n" + GOOD + b"\r\n" + GOOD)
    assert [row.line for row in rows] == [2, 3] and all(row.pose == (0.6542, 0.7964, 1.0886, 0.0, 0.0) for row in rows)


@pytest.mark.parametrize("data, reason", [
    (b"", "the file is empty"),
    (b"\xff\xfeX\x00,\x00", "this file is UTF-16"),
    (b"X,Y,Z,alpha\n" + GOOD, "got 'X,Y,Z,alpha'"),
    (b"X,Y,Z,alpha,gamma,beta\n", "got 'X,Y,Z,alpha,gamma,beta'"),
    (b"\xff,Y,Z,alpha,gamma\n", r"got '\ufffd,Y,Z,alpha,gamma'"),
    (b"X" * 300_000 + b"\n", "got '<300000 bytes>'"),
    (b"\n" + HEADER, "got ''"),
    (b"\xef\xbb\xbfX,Y,Z,alpha,gamma" + b" " * 70_000 + b"\n", "got 'X,Y,Z,alpha,<70005 bytes>'"),
])
def test_a_bad_header_is_a_usage_error(data, reason):
    with pytest.raises(UserError) as error:
        rows_of(data)
    assert str(error.value).startswith("<input>: the first line must be the header X,Y,Z,alpha,gamma")
    assert reason in str(error.value)


def test_cli_csv_errors_are_text_lines_without_json_and_json_with_it(tmp_path):
    path = tmp_path / "poses.csv"
    path.write_bytes(b"\xef\xbb\xbf" + HEADER + GOOD + b"\n\n0.65_42,1,1,0,0\n0.6542,\xff,1,0,0\n0.6,3.0,1.0,0,0\n")
    text = run("ik", "--input", path)
    assert text.returncode == 0 and text.stderr == ""
    lines = text.stdout.splitlines()
    assert lines[0].startswith("line 2: pose (0.6542, 0.7964, 1.0886, 0, 0): ok") and lines[1].startswith("  mode 000")
    assert lines[2:] == ["line 3: invalid_input: empty line",
                         "line 4: invalid_input: column 1 (X): '0.65_42' is not a number (decimal: -1.25, 3e-2)",
                         "line 5: invalid_input: column 2 (Y): not valid UTF-8 (byte 0xff)",
                         "line 6: pose (0.6, 3, 1, 0, 0): unreachable (link D/E)"]
    assert "{" not in text.stdout
    records = [json.loads(line) for line in run("ik", "--input", path, "--json").stdout.splitlines()]
    assert [r["line"] for r in records] == [2, 3, 4, 5, 6]
    assert records[0]["status"] == "ok" and records[0]["pose"] == [0.6542, 0.7964, 1.0886, 0.0, 0.0]
    assert records[1] == {"line": 3, "status": "invalid_input", "error": "empty line"}
    assert records[3] == {"line": 5, "status": "invalid_input", "error": "column 2 (Y): not valid UTF-8 (byte 0xff)"}
    assert records[4]["status"] == "unreachable"


@pytest.mark.parametrize("target", ["missing.csv", "."])
def test_an_unreadable_csv_is_a_usage_error(tmp_path, target):
    result = run("ik", "--input", tmp_path / target)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith(f"gantrytau ik: {tmp_path / target}: cannot read (")


# ---------------------------------------------------------------------------------------------
# CSV of poses: properties

_NUMBER_CHARS = set("0123456789+-.eE")


def expected(line: bytes):
    """What a line must give, worked out without the reader: ('pose', values) or ('error', column)."""
    fields = line.split(b",")
    if len(fields) == 1 and not fields[0].strip(b" \t\r"):
        return "error", None
    if len(fields) != 5:
        return "error", None
    values = []
    for index, field in enumerate(fields):
        column = f"column {index + 1} ({pose_csv.CSV_HEADER[index]})"
        try:
            text = field.decode("utf-8").strip(" \t\r")
        except UnicodeDecodeError:
            return "error", column
        # Python's float() over these characters alone is the documented grammar (no "_", no words)
        if len(field) > 100 or not text or not set(text) <= _NUMBER_CHARS:
            return "error", column
        try:
            value = float(text)
        except ValueError:
            return "error", column
        if not math.isfinite(value):
            return "error", column
        values.append(value)
    return "pose", tuple(values)


blanks = st.text(alphabet=" \t", max_size=3)
number_texts = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.floats(-3.0, 3.0).map(lambda v: f"{v:.6f}"),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda v: f"{v:.3E}"),
    st.integers(-10 ** 30, 10 ** 30).map(str),
    st.from_regex(NUMBER, fullmatch=True),
)
good_lines = st.lists(st.tuples(blanks, number_texts, blanks).map("".join), min_size=5, max_size=5).map(
    lambda fields: ",".join(fields).encode())
text_lines = st.text(st.characters(exclude_characters="\n", exclude_categories=("Cs",)), max_size=40).map(lambda t: t.encode("utf-8"))
byte_lines = st.binary(max_size=60).map(lambda b: b.replace(b"\n", b""))


@st.composite
def mutated_lines(draw):
    """A good line with one value replaced by junk, or a comma dropped or added."""
    fields = draw(good_lines).split(b",")
    index = draw(st.integers(0, 4))
    kind = draw(st.sampled_from(["junk", "bytes", "drop", "add"]))
    if kind == "junk":
        fields[index] = draw(text_lines).replace(b",", b"")
    elif kind == "bytes":
        fields[index] = draw(byte_lines).replace(b",", b"")
    elif kind == "drop":
        del fields[index]
    else:
        fields.insert(index, b"1")
    return b",".join(fields)


any_lines = st.one_of(good_lines, good_lines, mutated_lines(), text_lines, byte_lines, st.just(b""))


@st.composite
def csv_files(draw):
    lines = draw(st.lists(any_lines, max_size=12))
    ending = draw(st.sampled_from([b"\n", b"\r\n"]))
    lines = [line + ending[:-1] for line in lines]  # a CRLF's CR belongs to its line's last value
    bom = draw(st.sampled_from([b"", b"\xef\xbb\xbf"]))
    data = bom + b"X,Y,Z,alpha,gamma" + ending + b"".join(line + b"\n" for line in lines)
    if lines and lines[-1] and draw(st.booleans()):
        data = data[:-1]  # no newline at the end
    return data, lines


@pytest.mark.property
@given(csv_files())
def test_property_every_csv_line_is_read_as_its_pose_or_named_as_bad(case):
    data, lines = case
    rows = rows_of(data)
    assert [row.line for row in rows] == list(range(2, len(lines) + 2))  # one each, in order
    for line, row in zip(lines, rows):
        kind, detail = expected(line)
        event(f"line: {kind}")
        if kind == "pose":
            assert row.error is None and row.pose == detail, (line, row)
        else:
            assert row.pose is None and row.error, (line, row)
            if detail:
                assert row.error.startswith(detail), (line, row)


@pytest.mark.property
@given(csv_files())
def test_property_every_good_csv_line_is_solved_and_every_record_is_json(case):
    data, lines = case
    count = 0
    for row, result in pose_csv.ik_rows(io.BytesIO(data), KINEMATICS):
        count += 1
        if row.error is None:
            assert result is not None and result.pose == row.pose and result.status in STATUS_NAMES
            record = {"line": row.line, **result.as_dict()}
        else:
            assert result is None
            record = {"line": row.line, "status": "invalid_input", "error": row.error}
        assert json.loads(dump(record))["line"] == row.line
    assert count == len(lines)


@pytest.mark.property
@given(st.binary(max_size=200))
def test_property_any_bytes_after_the_header_never_raise(body):
    rows = rows_of(HEADER + body)
    assert [row.line for row in rows] == list(range(2, 2 + len(rows)))
    assert all((row.pose is None) != (row.error is None) for row in rows)


# ---------------------------------------------------------------------------------------------
# Path programs: properties

anything = st.one_of(st.floats(), st.integers(), st.integers(-2 ** 80, 2 ** 80), st.integers(2 ** 1024, 2 ** 1100),
                     st.booleans(), st.none(),
                     st.text(max_size=4), st.lists(st.integers(), max_size=2))


def _in_bounds(column):
    low, high, _ = BOUNDS[column]
    return st.floats(max(low, 0.001), high) if column == "vel" else st.floats(low, high)


def _value(column):
    return st.one_of(_in_bounds(column), st.floats(), anything)


valid_moves = st.tuples(*[_in_bounds(c) for c in COLUMNS]).map(list)
valid_programs = st.fixed_dictionaries(
    {"moves": st.lists(valid_moves, min_size=2, max_size=6)},
    optional={"loops": st.integers(1, 3), "seed_compatible": st.booleans(),
              **{key: _in_bounds(key) for key in ("max_accel", "ori_speed", "ori_accel")}})


@st.composite
def perturbed_programs(draw):
    """A valid program with one thing wrong or odd: a value, an option, loops, a move's length."""
    data = draw(valid_programs)
    where = draw(st.sampled_from(["value", "first vel", "option", "loops", "length", "key"]))
    move = draw(st.integers(0, len(data["moves"]) - 1))
    if where == "value":
        column = draw(st.integers(0, 6))
        data["moves"][move][column] = draw(_value(COLUMNS[column]))
    elif where == "first vel":
        data["moves"][0][5] = 0.0
    elif where == "option":
        key = draw(st.sampled_from(["max_accel", "ori_speed", "ori_accel", "seed_compatible"]))
        data[key] = draw(st.one_of(st.floats(), anything))
    elif where == "loops":
        data["loops"] = draw(st.one_of(st.integers(-2, 300), anything))
    elif where == "length":
        data["moves"][move] = draw(st.lists(_in_bounds("X"), max_size=9))
    else:
        data[draw(st.text(max_size=6))] = draw(anything)
    return data


wild_programs = st.fixed_dictionaries(
    {"moves": st.one_of(st.lists(st.lists(anything, max_size=8), max_size=4), anything)},
    optional={"loops": anything, "seed_compatible": anything, "max_accel": anything})
programs = st.one_of(valid_programs, perturbed_programs(), perturbed_programs(), wild_programs)


@pytest.mark.property
@given(programs)
def test_property_a_path_program_is_refused_by_name_or_planned_in_finite_time(data):
    try:
        program = path_program_from_dict(data, "hyp.toml")
    except PathProgramError as error:
        message = str(error)
        assert message.startswith("hyp.toml: ") and len(message) < 400
        event("refused")
        return
    event("accepted")
    count = len(program.points())
    assert 2 <= count <= MAX_POINTS
    for move in program.moves:
        for value, column in zip(move, COLUMNS):
            low, high, _ = BOUNDS[column]
            assert low <= value <= high or (column == "vel" and value == 0.0)
    for seed in (False, True):
        try:
            trajectory = make_trajectory(program, seed, tstep=0.01)
        except PathProgramError as error:
            assert str(error).startswith("hyp.toml: ")
            continue
        total = trajectory.total_time
        assert math.isfinite(total) and total >= 0.0
        try:
            assert 1 <= sample_count(total, 0.01) <= MAX_SAMPLES
            event("planned")
        except UserError as error:
            event("too many samples")
            assert "at dt = 0.01 s" in str(error) and f"{total:.6g} s" in str(error)
        for t in (0.0, 0.5 * total, total):
            for vector in trajectory.evaluate(t):
                assert all(math.isfinite(v) for v in vector), (t, vector)


@pytest.mark.property
@given(st.one_of(st.binary(max_size=120), st.text(max_size=120).map(str.encode),
                 st.integers(1, 3000).map(lambda n: b"a = " + b"[" * n + b"]" * n)))
def test_property_any_path_file_is_read_or_refused_by_name(content):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "any.toml"
        path.write_bytes(content)
        try:
            load_path_program(path)
        except PathProgramError as error:
            assert str(error).startswith(f"{path}: ") or str(error).startswith("any.toml: ")


# ---------------------------------------------------------------------------------------------
# TOML files (reproducer 13)

@pytest.mark.parametrize("content, reason", [
    (b"a = " + b"[" * 5000 + b"]" * 5000, "not valid TOML (nested too deep for the parser)"),
    (b"a = " + b"{b = " * 3000 + b"1" + b"}" * 3000, "not valid TOML"),
    (b"loops = " + b"1" * 5000, "not valid TOML (Exceeds the limit (4300 digits)"),
    (b"loops = 1 # caf\xe9\n", "cannot read path program: not valid UTF-8 (byte 0xe9 on line 1)"),
    (b"loops = 1\nmoves = [\n]\n\xff", "not valid UTF-8 (byte 0xff on line 4)"),
])
def test_read_toml_turns_every_failure_into_the_callers_error(tmp_path, content, reason):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(PathProgramError) as error:
        read_toml(path, PathProgramError, "path program")
    assert str(error.value).startswith(f"{path}: ") and reason in str(error.value)
    result = run("plan", path)
    assert result.returncode == 2 and "Traceback" not in result.stderr and reason in result.stderr


def test_a_geometry_nested_too_deep_is_a_user_error(tmp_path):
    path = tmp_path / "deep_geometry.toml"
    path.write_text("a = " + "[" * 5000 + "]" * 5000)
    result = run("regenerate", "--geometry", path, "--output", tmp_path / "out")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "deep_geometry.toml: not valid TOML (nested too deep" in result.stderr
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------------------------------------
# Output paths and temporaries (reproducers 13 and 16)

def test_regenerate_into_a_file_is_a_usage_error(tmp_path):
    target = tmp_path / "a_file"
    target.write_text("mine")
    result = run("regenerate", "--output", target)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr == f"gantrytau regenerate: --output {target}: not a folder\n"
    assert target.read_text() == "mine" and list(tmp_path.iterdir()) == [target]


def test_regenerate_where_no_folder_can_be_made_is_a_user_error():
    result = run("regenerate", "--output", "/proc/x")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith("gantrytau regenerate: /proc/x/") and "cannot write (" in result.stderr


@pytest.mark.parametrize("target", ["a_file/out.csv", "/proc/x/out.csv", "/proc/version"])
def test_write_atomically_refuses_with_a_user_error(tmp_path, target):
    (tmp_path / "a_file").write_text("mine")
    path = Path(target) if target.startswith("/") else tmp_path / target
    for make_folder in (False, True):
        with pytest.raises(UserError, match=f"^{re.escape(str(path))}: cannot write "):
            write_atomically(path, "text", make_folder=make_folder)


def _age(path: Path, seconds: float) -> None:
    then = time.time() - seconds
    os.utime(path, (then, then))


def test_stale_temporaries_of_the_target_are_removed_and_nothing_else(tmp_path):
    target = tmp_path / "out.csv"
    names = {".out.csv.abcd1234": "stale", ".out.csv.fresh123": "fresh", ".out.csv.bak": "not ours",
             ".out.csv.abcd12345": "not ours", ".other.csv.abcd1234": "another target's", "out.csv.abcd1234": "not ours"}
    for name, kind in names.items():
        (tmp_path / name).write_text(kind)
        if kind != "fresh":
            _age(tmp_path / name, STALE_TEMPORARY_SECONDS + 60)
    (tmp_path / ".out.csv.link1234").symlink_to(tmp_path / ".other.csv.abcd1234")
    (tmp_path / ".out.csv.fold1234").mkdir()
    write_atomically(target, "new\n")
    left = sorted(p.name for p in tmp_path.iterdir())
    assert ".out.csv.abcd1234" not in left
    assert left == sorted([".out.csv.fresh123", ".out.csv.bak", ".out.csv.abcd12345", ".other.csv.abcd1234",
                           "out.csv.abcd1234", ".out.csv.link1234", ".out.csv.fold1234", "out.csv"])
    assert target.read_text() == "new\n"
    assert remove_stale_temporaries(target, older_than=-1.0) == [tmp_path / ".out.csv.fresh123"]


# a plan that kills itself (SIGKILL: no clean-up runs) once KILLED_AFTER of its samples have gone
# into the CSV: a kill mid-write at a known point, with no race against the clock
KILLED_MID_WRITE = """
import os, signal, sys
from gantrytau.path import check

planned = check.preflight


def preflight(*args, sink=None, **options):
    written = [0]

    def dying(row):
        sink(row)
        written[0] += 1
        if written[0] == int(sys.argv[3]):
            os.kill(os.getpid(), signal.SIGKILL)
    return planned(*args, sink=dying, **options)


check.preflight = preflight
check.plan_and_check(sys.argv[1], dt=0.01, csv=sys.argv[2])
"""
KILLED_AFTER = 4000  # of the SHORT PATH's 8,511 samples at 10 ms: well past the file's first buffer


def test_a_plan_killed_while_writing_leaves_a_named_temporary_that_a_later_write_removes(tmp_path):
    out = tmp_path / "out.csv"
    pattern = temporary_pattern(out)
    killed = subprocess.run([sys.executable, "-c", KILLED_MID_WRITE, str(PATHS / "short_path.toml"), str(out),
                             str(KILLED_AFTER)], capture_output=True, text=True, timeout=300)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    strays = [p for p in tmp_path.iterdir() if pattern.fullmatch(p.name) and p.stat().st_size > 0]
    (stray,) = strays
    assert not out.exists() and stray.name.startswith(".out.csv.")
    plan_and_check(PATHS / "short_path.toml", dt=0.5, csv=out)   # a fresh temporary may be a write under way
    assert stray.exists() and out.exists()
    _age(stray, STALE_TEMPORARY_SECONDS + 1)
    plan_and_check(PATHS / "short_path.toml", dt=0.5, csv=out)
    assert sorted(tmp_path.iterdir()) == [out]
