"""Hostile geometries: each is refused with a message naming the failed check, nothing is written,
and whatever passes every check regenerates to C that compiles strictly and agrees with the check.

The regression tests are the reproduced defects (values of 1e308, impossible machines); the
property tests (Hypothesis, `-m property`; `make property` runs them long) throw perturbed,
hostile, mistyped and incomplete geometry dicts at the loader and the model check.
"""
from __future__ import annotations

import copy
import math
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, event, given, settings
from hypothesis import strategies as st

from gantrytau.codegen.printers import NonFiniteLiteral, float_literal
from gantrytau.codegen.render import regenerate, render_all
from gantrytau.model.geometry import (DEFAULT_GEOMETRY_FILE, HOME_ANGLE_LIMIT, HOME_POSITION_LIMIT, LINK_LENGTH_MAX,
                                LINK_LENGTH_MIN, LINK_NAMES, OFFSET_LIMIT, GeometryError, geometry_from_dict,
                                load_geometry)
from gantrytau.derive.geometry_check import (CHECK_ARM3, CHECK_BASE_JOINTS, CHECK_CONDITION, CHECK_HOME,
                                      CHECK_HOME_LENGTHS, CHECK_HOME_LIMITS, CHECK_PLATFORM_JOINTS, CHECK_REACH, CHECKS,
                                      MAX_HOME_CONDITION, ModelCheckError, check_geometry_model, platform_radius)

ROOT = Path(__file__).resolve().parent.parent
RUNTIME_SOURCES = [ROOT / "runtime" / "c" / "gantrytau.c", ROOT / "runtime" / "c" / "gantrytau_path.c"]
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wshadow", "-O1"]
DEFAULT = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())


def _variant(change) -> dict:
    data = copy.deepcopy(DEFAULT)
    change(data)
    return data


def _write_toml(data: dict, path: Path) -> Path:
    """A geometry dict back as TOML (only the shapes a geometry file has)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v) if math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(v)

    lines = []
    for name, table in data["links"].items():
        lines.append(f"[links.{name}]")
        lines += [f"{k} = {value(v)}" for k, v in table.items()]
    lines.append("[home]")
    lines += [f"{k} = {value(v)}" for k, v in data["home"].items()]
    if "limits" in data:  # the limits too (the joint table is no input of the checks)
        lines.append("[limits]")
        lines += [f"{k} = {value(v)}" for k, v in data["limits"].items() if k != "cones"]
        lines.append("[limits.cones]")
        lines += [f"{k} = {value(v)}" for k, v in data["limits"]["cones"].items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _set(link, key, value):
    return lambda data: data["links"][link].__setitem__(key, value)


def _set_item(link, key, index, value):
    return lambda data: data["links"][link][key].__setitem__(index, value)


def _all_lengths(value):
    def change(data):
        for name in LINK_NAMES:
            data["links"][name]["locked_length" if name in "CF" else "length"] = value
    return change


def _coincide(moved, onto):
    def change(data):
        for key in ("platform_offset", "base_offset"):
            data["links"][moved][key] = list(data["links"][onto][key])
    return change


def _home(index, value):
    return lambda data: data["home"]["pose"].__setitem__(index, value)


# The reproduced defects: (change, the check that refuses it or None for the loader, message).
REPRODUCERS = {
    "offset 1e308": (_set_item("A", "base_offset", 1, 1e308), None,
                     "links.A.base_offset[1]: 1e+308 m is outside the sane range [-10, 10] m"),
    "length 1e308": (_set("B", "length", 1e308), None,
                     "links.B.length: 1e+308 m is above the maximum link length 20.0 m"),
    "D and E at equal x": (_set_item("E", "platform_offset", 0, 0.1126), CHECK_ARM3,
                           "arm-3 triangle check failed: the x offsets of the D and E platform joints "
                           "(links.D.platform_offset[0] = 0.1126 m, links.E.platform_offset[0] = 0.1126 m) "
                           "differ by 0 mm, at least 10 mm needed"),
    "all links 1 mm": (_all_lengths(0.001), None, "links.A.length: 0.001 m is below the minimum link length 0.01 m"),
    "F at D": (_coincide("F", "D"), CHECK_PLATFORM_JOINTS,
               "distinct platform joints check failed: the platform joints of links D and F "
               "(links.D.platform_offset, links.F.platform_offset) are 0 mm apart, at least 10 mm needed"),
    "B at C": (_coincide("B", "C"), CHECK_PLATFORM_JOINTS,
               "distinct platform joints check failed: the platform joints of links B and C "
               "(links.B.platform_offset, links.C.platform_offset) are 0 mm apart, at least 10 mm needed"),
    "home 1e6 m up": (_home(2, 1e6), None, "home.pose[2]: 1000000.0 m is outside the sane range [-10, 10] m"),
}

# One geometry failing each model check after the loader accepted it.
MODEL_FAILURES = {
    "F base at D base": (_set("F", "base_offset", [0.0, 0.125, 0.188]), CHECK_BASE_JOINTS,
                         "distinct base joints check failed: the base joints of links D and F on cart 3 "
                         "(links.D.base_offset, links.F.base_offset) are 0 mm apart, at least 10 mm needed"),
    "B base 5 mm from C base": (_set("B", "base_offset", [0.0, 0.2425, 1.4]), CHECK_BASE_JOINTS,
                                "the base joints of links B and C on cart 2 (links.B.base_offset, "
                                "links.C.base_offset) are 5 mm apart"),
    "all links 0.5 m": (_all_lengths(0.5), CHECK_REACH,
                        "link reach check failed: link A (links.A.length = 0.5 m) cannot reach from its track "
                        "(y, z) = (0 m, 1.6 m) to its platform joint at the home pose: the TCP is 0.946458 m from "
                        "the track and the joint within 0.065 m of the TCP, so at least 0.881458 m needed"),
    "home 5 m up": (_home(2, 5.0), CHECK_REACH, "link reach check failed: link A"),
    "E too short for the triangle": (_set("E", "length", 1.05), CHECK_HOME,
                                     "home pose reachable check failed: links D and E cannot reach the home pose "
                                     "(0.6542, 0.7964, 1.0886, 0, 0) at any beta: the W polynomial (seed eq. 2.42) "
                                     "has no real root"),
    "A short at the home beta": (_set("A", "length", 0.9), CHECK_HOME,
                                 "home pose reachable check failed: link A (links.A.length = 0.9 m) cannot reach at "
                                 "the home pose (0.6542, 0.7964, 1.0886, 0, 0), beta = 0.628504: its platform joint "
                                 "is 0.919114 m from its track"),
    "home turned by gamma = 3": (_home(4, 3.0), CHECK_HOME,
                                 "no principal mode-000 solution at the home pose (0.6542, 0.7964, 1.0886, 0, 3): "
                                 "no right-hand arm-3 root with |beta| < pi/2"),
    "C's base on its platform joint at home": (_set("C", "base_offset", [0.95, 0.7339, 1.2074]), CHECK_HOME_LENGTHS,
                                               "home link lengths check failed: telescopic link C would be "),
    "home turned by gamma = 2.5": (_home(4, 2.5), CHECK_CONDITION,
                                   "home conditioning check failed: the 5x5 Jacobian at the home pose "
                                   "(0.6542, 0.7964, 1.0886, 0, 2.5) (beta = -1.27912) has condition number 240.7 "
                                   "with its angle columns divided by the platform radius 0.125 m; at most 100 "
                                   "allowed"),
    "cart 1's track ends before home": (lambda data: data["limits"]["actuators"].__setitem__("q1", [0.0, 1.65]),
                                        CHECK_HOME_LIMITS,
                                        "home within the limits check failed: q1 = -0.154774 m at the home pose "
                                        "(0.6542, 0.7964, 1.0886, 0, 0) (beta = 0.628504) is outside "
                                        "limits.actuators.q1 [0 m, 1.65 m]"),
}


def _refused_by_regenerate(tmp_path, data, message, check=None):
    """load + regenerate as `gantrytau regenerate` does, into a folder that must stay as it was."""
    path = _write_toml(data, tmp_path / "hostile.toml")
    out = tmp_path / "out"
    (out / "c").mkdir(parents=True)
    (out / "c" / "gantrytau.h").write_text("previous contents\n")
    before = _tree(out)
    with pytest.raises(GeometryError) as error:
        regenerate(load_geometry(path), out)
    assert message in str(error.value)
    assert str(error.value).startswith("hostile.toml: ")
    assert getattr(error.value, "check", None) == check
    assert _tree(out) == before
    assert sorted(p.name for p in out.rglob("*")) == ["c", "gantrytau.h"]  # not even a temporary file


@pytest.mark.parametrize("name", REPRODUCERS)
def test_reproduced_defect_is_refused_and_nothing_written(tmp_path, name):
    change, check, message = REPRODUCERS[name]
    _refused_by_regenerate(tmp_path, _variant(change), message, check)


@pytest.mark.parametrize("name", MODEL_FAILURES)
def test_each_model_check_refuses_with_its_numbers(tmp_path, name):
    change, check, message = MODEL_FAILURES[name]
    _refused_by_regenerate(tmp_path, _variant(change), message, check)


def test_every_check_has_a_failing_example():
    checks = {check for _, check, _ in REPRODUCERS.values()} | {check for _, check, _ in MODEL_FAILURES.values()}
    assert set(CHECKS) <= checks


@pytest.mark.parametrize("name", ["offset 1e308", "D and E at equal x"])
def test_cli_regenerate_exits_2_and_writes_nothing(tmp_path, name):
    change, _, message = REPRODUCERS[name]
    path = _write_toml(_variant(change), tmp_path / "hostile.toml")
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", "regenerate", "--geometry", str(path),
                             "--output", str(out)], capture_output=True, text=True)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists()


def test_default_geometry_passes_with_the_documented_numbers(geometry, c_kinematics):
    home = check_geometry_model(geometry)
    assert platform_radius(geometry) == 0.125
    assert 9.9 < home.condition <= 10.0
    reference = c_kinematics.ik([float(v) for v in geometry.home_pose])
    assert reference.status == "ok"
    assert home.beta == pytest.approx(reference.solutions[0].beta, abs=1e-12)
    assert home.q == pytest.approx(reference.solutions[0].q, abs=1e-12)


@pytest.mark.parametrize("value", [float("inf"), float("-inf"), float("nan"), 1e308 * 10])
def test_float_literal_refuses_non_finite(value):
    with pytest.raises(NonFiniteLiteral, match="cannot print"):
        float_literal(value)


def test_float_literal_refuses_numbers_beyond_double_range():
    from fractions import Fraction

    import sympy as sp

    for value in (Fraction(10) ** 400, -Fraction(10) ** 400, sp.Integer(10) ** 400, sp.Rational(1, 3) * 10 ** 400):
        with pytest.raises(NonFiniteLiteral, match=r"its double is -?inf"):
            float_literal(value)
    assert float_literal(Fraction(1, 10**400)) == "0.0"  # underflow is a finite double


def test_printers_refuse_sympy_infinities():
    import sympy as sp

    from gantrytau.codegen.printers import print_c, print_python

    x = sp.Symbol("x")
    for expr in (x + sp.oo, x - sp.oo, x * sp.nan, sp.zoo * x, x * sp.Integer(10) ** 400):
        for printer in (print_c, print_python):
            with pytest.raises(NonFiniteLiteral):
                printer(expr)


# --- property tests ---------------------------------------------------------------------------

def _nodes(data, path=()):
    """Every (path, value) below the top level: tables, lists and leaves."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield path + (key,), value
            yield from _nodes(value, path + (key,))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield path + (index,), value
            yield from _nodes(value, path + (index,))


def _parent(data, path):
    for key in path[:-1]:
        data = data[key]
    return data


HOSTILE_NUMBERS = st.sampled_from([
    1e308, -1e308, 1.7976931348623157e308, 5e-324, -0.0, 0, 0.0, 10**400, -(10**400), 2**63, 10, 10.0,
    10.000000000000002, -10.000000000000002, 0.01, 0.009999999999999998, 20, 20.000000000000004, math.pi, -math.pi,
    3.1415926535897936, 1e6, float("inf"), float("-inf"), float("nan"), 1.0, 2, 3, 4])
HOSTILE_VALUES = st.one_of(
    HOSTILE_NUMBERS, st.floats(), st.integers(), st.booleans(), st.none(), st.text(max_size=4),
    st.sampled_from(["seed", "assumed", "A", "length", "telescopic"]),
    st.lists(st.one_of(st.floats(), st.integers(), st.text(max_size=2)), max_size=6),
    st.dictionaries(st.one_of(st.text(max_size=3), st.integers()), st.integers(), max_size=2),
)
NEW_KEYS = st.one_of(st.sampled_from(["length", "locked_length", "telescopic", "colour", "G", "pose", "source",
                                      "platform_offset", "cart"]), st.text(max_size=3), st.integers(), st.none())


@st.composite
def hostile_geometry_dicts(draw):
    """The default geometry with a few hostile edits: a value replaced (hostile numbers, wrong
    types), a key deleted, a key added (wrong names, non-string keys), a number nudged."""
    data = copy.deepcopy(DEFAULT)
    for _ in range(draw(st.integers(1, 4))):
        nodes = list(_nodes(data))
        if not nodes:
            break
        path, value = draw(st.sampled_from(nodes))
        parent = _parent(data, path)
        kind = draw(st.sampled_from(["replace", "replace", "delete", "add", "nudge"]))
        if kind == "replace":
            parent[path[-1]] = draw(HOSTILE_VALUES)
        elif kind == "delete":
            del parent[path[-1]]
        elif kind == "add" and isinstance(value, (dict, list)):
            if isinstance(value, dict):
                value[draw(NEW_KEYS)] = draw(HOSTILE_VALUES)
            else:
                value.append(draw(HOSTILE_VALUES))
        elif kind == "nudge" and isinstance(value, (int, float)) and not isinstance(value, bool):
            factor, shift = draw(st.sampled_from([-1, 0, 1e-9, 1e3, 1e300])), draw(st.floats(-1e-3, 1e-3))
            try:
                parent[path[-1]] = value * factor + shift
            except OverflowError:  # an integer such as 10**400 (an earlier edit's) times a float: left as it is
                pass
    return data


def _within_sane_ranges(geometry) -> bool:
    for link in geometry.links:
        for value in (*link.platform_offset, *link.base_offset):
            if not -OFFSET_LIMIT <= value <= OFFSET_LIMIT:
                return False
        length = link.locked_length if link.telescopic else link.length
        if not LINK_LENGTH_MIN <= length <= LINK_LENGTH_MAX or type(link.cart) is not int:
            return False
    position, angles = geometry.home_pose[:3], geometry.home_pose[3:]
    return (all(-HOME_POSITION_LIMIT <= v <= HOME_POSITION_LIMIT for v in position)
            and all(-HOME_ANGLE_LIMIT <= v <= HOME_ANGLE_LIMIT for v in angles))


@pytest.mark.property
@given(hostile_geometry_dicts())
def test_loader_refuses_hostile_dicts_only_with_geometry_error(data):
    try:
        geometry = geometry_from_dict(data, "hostile.toml")
    except GeometryError as error:
        assert str(error).startswith("hostile.toml: ")
        event("refused: " + re.sub(r"\[\d\]|links\.\w\.", "", str(error).split(": ")[1])[:24])
        return
    event("accepted")
    assert _within_sane_ranges(geometry)
    for link in geometry.links:
        for value in (*link.platform_offset, *link.base_offset, link.length or link.locked_length):
            assert math.isfinite(float(value))


# Random geometries for the model check: every value of the default moved by up to `spread` of
# itself plus up to `spread` x 0.1 m (angles by `spread` rad), cheap-checked, then model-checked.
# The mass model ([dynamics]) enters neither the model check nor the kernels, and its inertia is
# one symmetric matrix that independent moves would break: it is left as it is here
# (tests/test_mass_model.py throws hostile tables at it).
NUMBER_PATHS = [path for path, value in _nodes(DEFAULT)
                if path[0] != "dynamics"
                and (isinstance(value, float) or (isinstance(value, int) and not isinstance(value, bool)
                                                  and path[-1] != "cart"))]


@st.composite
def perturbed_geometry_dicts(draw, spreads=(0.01, 0.03, 0.1, 0.3)):
    spread = draw(st.sampled_from(spreads))
    moves = draw(st.lists(st.floats(-1.0, 1.0), min_size=len(NUMBER_PATHS), max_size=len(NUMBER_PATHS)))
    data = copy.deepcopy(DEFAULT)
    for path, move in zip(NUMBER_PATHS, moves):
        parent = _parent(data, path)
        value = parent[path[-1]]
        parent[path[-1]] = value + spread * move * (abs(value) + 0.1)
    return data


@st.composite
def anywhere_in_range_dicts(draw):
    """Any value anywhere in its sane range: the model check's worst inputs."""
    data = copy.deepcopy(DEFAULT)
    offset = st.floats(-float(OFFSET_LIMIT), float(OFFSET_LIMIT))
    for name in LINK_NAMES:
        link = data["links"][name]
        link["platform_offset"] = draw(st.lists(st.floats(-0.5, 0.5) | offset, min_size=3, max_size=3))
        link["base_offset"] = draw(st.lists(offset, min_size=3, max_size=3))
        link["locked_length" if name in "CF" else "length"] = draw(
            st.floats(float(LINK_LENGTH_MIN), float(LINK_LENGTH_MAX)))
    position = st.floats(-float(HOME_POSITION_LIMIT), float(HOME_POSITION_LIMIT))
    angle = st.floats(-3.14159, 3.14159)
    data["home"]["pose"] = draw(st.tuples(position, position, position, angle, angle).map(list))
    return data


def _model_outcome(data) -> str:
    try:
        geometry = geometry_from_dict(data, "random.toml")
    except GeometryError:
        return "refused at load"
    try:
        home = check_geometry_model(geometry)
    except ModelCheckError as error:
        assert error.check in CHECKS
        assert str(error).startswith(f"random.toml: {error.check} check failed: ")
        return error.check
    assert math.isfinite(home.beta) and abs(home.beta) < math.pi / 2
    assert all(math.isfinite(v) for v in home.q)
    assert home.condition <= MAX_HOME_CONDITION
    return "accepted"


MODEL_EXAMPLES = max(20, settings.default.max_examples // 4)      # ~0.05 s each
COMPILE_EXAMPLES = max(8, settings.default.max_examples // 100)  # ~4 s each: 8 in the suite, 200 in make property


@pytest.mark.property
@settings(max_examples=MODEL_EXAMPLES)
@given(perturbed_geometry_dicts())
def test_model_check_on_perturbed_geometries_raises_only_model_check_error(data):
    event(_model_outcome(data))


@pytest.mark.property
@settings(max_examples=MODEL_EXAMPLES)
@given(anywhere_in_range_dicts())
def test_model_check_on_any_in_range_geometry_raises_only_model_check_error(data):
    event(_model_outcome(data))


DRIVER = r"""
#include <stdio.h>
#include "gantrytau.h"
int main(void)
{
    const double home[5] = { %s };
    gt_solution solution;
    double j5x5[25];
    int link = GT_LINK_NONE, i;
    gt_status status = gt_ik(home, 0, &solution, &link);
    if (status != GT_OK) {
        printf("ik %%s %%s\n", gt_status_name(status), gt_link_name(link));
        return 1;
    }
    status = gt_jacobians(home, &solution, j5x5, NULL);
    printf("%%s %%.17g", gt_status_name(status), solution.beta);
    for (i = 0; i < 5; ++i)
        printf(" %%.17g", solution.q[i]);
    for (i = 0; i < 25; ++i)
        printf(" %%.17g", j5x5[i]);
    printf("\n");
    return 0;
}
"""


@pytest.mark.property
@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
@settings(max_examples=COMPILE_EXAMPLES, phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.shrink],
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(perturbed_geometry_dicts(spreads=(0.01, 0.03)))
def test_accepted_geometry_regenerates_to_strict_c_that_agrees_with_the_check(data):
    import tempfile

    assume(data != DEFAULT)  # the default's own C is compiled by test_generated.py
    try:
        geometry = geometry_from_dict(data, "random.toml")
        home = check_geometry_model(geometry)
    except GeometryError:
        assume(False)
    rendered = render_all(geometry)
    for name in ("c/gantrytau_kernels.h", "python/kernels.py"):  # what the geometry enters (no prose)
        assert not re.search(r"\b(inf|nan|INFINITY|NAN|HUGE_VAL)\b", rendered[name]), name
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for name, text in rendered.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text)
        pose = ", ".join(repr(float(v)) for v in geometry.home_pose)
        (folder / "driver.c").write_text(DRIVER % pose)
        binary = folder / "driver"
        compiled = subprocess.run(["gcc", *STRICT, "-I", str(folder / "c"), *map(str, RUNTIME_SOURCES),
                                   str(folder / "driver.c"), "-lm", "-o", str(binary)], capture_output=True, text=True)
        assert compiled.returncode == 0, compiled.stderr[:4000]
        run = subprocess.run([str(binary)], capture_output=True, text=True)
    # The generated solver finds the principal solution the check found, with the same Jacobian.
    assert run.returncode == 0, run.stdout
    fields = run.stdout.split()
    assert fields[0] == "ok"
    values = np.array([float(v) for v in fields[1:]])
    assert values[0] == pytest.approx(home.beta, abs=1e-9)
    assert values[1:6] == pytest.approx(home.q, abs=1e-9)
    jacobian = values[6:].reshape(5, 5)
    scaled = jacobian.copy()
    scaled[:, 3:] /= home.platform_radius
    assert np.linalg.cond(scaled) == pytest.approx(home.condition, rel=1e-6)
