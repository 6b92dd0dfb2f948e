"""The mass model (issue 28 item 1, docs/model.md#mass-model): the geometry's [dynamics] table and
the drive train's. The shipped values load; every refusal names its field; a geometry without
the table hashes as before; the inertial parameters and the tube lengths."""
from __future__ import annotations

import copy
import math
import tomllib
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gantrytau.model.drive_train import (DEFAULT_DRIVE_TRAIN_FILE, DYNAMICS_KEYS, DriveTrainError,
                                         load_drive_train)
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, GeometryError, geometry_from_dict, load_geometry
from gantrytau.model.mass_model import INERTIAL_PARAMETER_NAMES

DEFAULT = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
TILTED_FILE = DEFAULT_GEOMETRY_FILE.parent / "tilted_example.toml"
DRIVE_TEXT = DEFAULT_DRIVE_TRAIN_FILE.read_text()
# the shipped geometry's hash before it had a [dynamics] table (it had every other table it has now)
HASH_WITHOUT_DYNAMICS = "efa25ea400322263"
_DELETE = object()


def _geometry(changes: dict, name="bad.toml"):
    """The default geometry with `changes` ({"dynamics.platform.mass": value, ...}; _DELETE removes)."""
    data = copy.deepcopy(DEFAULT)
    for path, value in changes.items():
        *parents, leaf = path.split(".")
        table = data
        for key in parents:
            table = table[key]
        if value is _DELETE:
            del table[leaf]
        else:
            table[leaf] = value
    return geometry_from_dict(data, name)


# --- the shipped values --------------------------------------------------------------------------

def test_the_shipped_mass_model_loads_with_its_values_and_sources():
    model = load_geometry().mass_model
    assert model is not None
    assert model.gravity == (0, 0, Fraction("-9.81"))
    assert model.cart_mass == (10, Fraction("12.5"), Fraction("13.5"))
    assert model.link_mass == (1, Fraction("0.95"), 1, 1)
    c, f = model.telescopic
    assert (c.link, c.outer_mass, c.outer_length, c.inner_mass, c.inner_length) == (
        "C", Fraction("0.8"), Fraction("0.7"), Fraction("0.5"), Fraction("0.6"))
    assert (f.link, f.outer_mass, f.outer_length, f.inner_mass, f.inner_length) == (
        "F", Fraction("0.88"), Fraction("0.8"), Fraction("0.53"), Fraction("0.7"))
    assert model.tube("F") is f
    p = model.platform
    assert p.mass == Fraction("4.5") and p.com == (0, 0, Fraction("-0.04"))
    assert p.inertia == ((Fraction("0.03"), 0, 0), (0, Fraction("0.025"), 0), (0, 0, Fraction("0.042")))
    assert dict(model.sources) == {"gravity": "assumed", "cart_mass": "assumed", "link_mass": "assumed"}
    assert all(dict(t.sources) == dict.fromkeys(("outer_mass", "outer_length", "inner_mass", "inner_length"),
                                                "assumed") for t in model.telescopic)
    assert dict(p.sources) == {"mass": "assumed", "com": "assumed", "inertia": "assumed"}
    # the generated copy is the shipped file, so the default machine has the same model
    from gantrytau.machine.machine import default_machine
    assert default_machine().geometry.mass_model == model


def test_the_shipped_tubes_fit_and_overlap_within_the_limits():
    geometry = load_geometry()
    for tube, (lowest, highest) in zip(geometry.mass_model.telescopic, geometry.limits.actuators[3:]):
        assert max(tube.outer_length, tube.inner_length) <= lowest
        assert tube.outer_length + tube.inner_length > highest  # the tubes overlap at the longest


def test_the_shipped_drive_train_dynamics_load():
    drive = load_drive_train()
    dynamics = drive.dynamics
    assert dynamics.rotor_inertia == (6e-5, 6e-5, 6e-5, 2.5e-5, 2.5e-5)
    assert dynamics.viscous == (40.0, 40.0, 40.0, 20.0, 20.0)
    assert dynamics.coulomb == (10.0, 10.0, 10.0, 6.0, 6.0)
    assert dynamics.rated_torque == (1.3, 1.3, 1.3, 0.64, 0.64)
    assert dynamics.peak_torque == (3.8, 3.8, 3.8, 1.9, 1.9)
    assert dict(dynamics.sources) == dict.fromkeys(DYNAMICS_KEYS, "assumed")
    # the existing fields are what they were
    assert (drive.max_speed_rpm, drive.velocity_loop_time_constant) == (3000.0, 0.0011)
    assert drive.belt_ratio == (2.0, 2.0, 2.0, 1.0, 1.0) and drive.lead == (0.02, 0.02, 0.02, 0.01, 0.01)
    # the figures docs/model.md#mass-model quotes: J n^2 and the rated force at the actuator
    n = drive.motor_speed_per_actuator_speed()
    assert [round(j * g * g) for j, g in zip(dynamics.rotor_inertia, n)] == [24, 24, 24, 10, 10]
    assert [round(t * g) for t, g in zip(dynamics.rated_torque, n)] == [817, 817, 817, 402, 402]


# --- without the table ---------------------------------------------------------------------------

def test_a_geometry_without_the_table_has_no_masses_and_keeps_its_hash():
    without = _geometry({"dynamics": _DELETE}, "old.toml")
    assert without.mass_model is None
    assert "dynamics" not in without.canonical_text()
    assert without.content_hash() == HASH_WITHOUT_DYNAMICS
    assert load_geometry().content_hash() != HASH_WITHOUT_DYNAMICS
    # the tilted fixture has no table either
    assert load_geometry(TILTED_FILE).mass_model is None


def test_the_values_are_hashed_and_the_notes_are_not():
    base = load_geometry().content_hash()
    assert _geometry({"dynamics.platform.mass": 4.6}).content_hash() != base
    assert _geometry({"dynamics.telescopic.F.inner_length": 0.71}).content_hash() != base
    assert _geometry({"dynamics.gravity": [0.0, 0.0, -9.80665]}).content_hash() != base
    assert _geometry({"dynamics.source.gravity": "seed, nowhere"}).content_hash() == base
    # an inertia symmetric within rounding (1e-15 of the element) is taken symmetric: the mean, exactly
    inertia = [[0.03, 0.001, 0.0], [0.001000000000000001, 0.025, 0.0], [0.0, 0.0, 0.042]]
    platform = _geometry({"dynamics.platform.inertia": inertia}).mass_model.platform
    assert platform.inertia[0][1] == platform.inertia[1][0] == (Fraction("0.001") + Fraction("0.001000000000000001")) / 2


def test_a_drive_train_without_the_table_has_no_dynamics(tmp_path):
    path = tmp_path / "drive.toml"
    path.write_text(DRIVE_TEXT[:DRIVE_TEXT.index("\n[dynamics]")] + "\n")
    drive = load_drive_train(path)
    assert drive.dynamics is None
    assert drive.belt_ratio == load_drive_train().belt_ratio


# --- the inertial parameters ---------------------------------------------------------------------

def test_inertial_parameters_of_the_shipped_model():
    model = load_geometry().mass_model
    pi = model.inertial_parameters()
    assert len(pi) == len(INERTIAL_PARAMETER_NAMES) == 21 and all(isinstance(v, float) for v in pi)
    assert pi[:11] == (10.0, 12.5, 13.5, 1.0, 0.95, 1.0, 1.0, 0.8, 0.5, 0.88, 0.53)
    assert pi[11:15] == (4.5, 0.0, 0.0, -0.18)
    # about the TCP: Ixx, Iyy gain m z^2 = 4.5 * 0.04^2 = 0.0072, Izz none
    assert pi[15:] == (0.0372, 0.0322, 0.042, 0.0, 0.0, 0.0)
    exact = model.inertial_parameters(exact=True)
    assert all(isinstance(v, Fraction) for v in exact) and exact[15] == Fraction("0.0372")
    assert model.tube_lengths() == (Fraction("0.7"), Fraction("0.6"), Fraction("0.8"), Fraction("0.7"))


def test_inertial_parameters_follow_the_parallel_axis_theorem():
    com = [0.02, -0.03, -0.05]
    inertia = [[0.03, 0.002, -0.001], [0.002, 0.025, 0.0015], [-0.001, 0.0015, 0.042]]
    model = _geometry({"dynamics.platform.com": com, "dynamics.platform.inertia": inertia}).mass_model
    pi = np.array(model.inertial_parameters())
    m, c, ic = 4.5, np.array(com), np.array(inertia)
    assert pi[11] == m and pi[12:15] == pytest.approx(m * c, abs=1e-15)
    io = ic + m * (c @ c * np.eye(3) - np.outer(c, c))
    expected = [io[0, 0], io[1, 1], io[2, 2], io[0, 1], io[0, 2], io[1, 2]]
    assert pi[15:] == pytest.approx(expected, abs=1e-15)
    # the same as summing point masses: a body of four point masses about its centre, then the TCP
    points = np.array([[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.0, 0.05, 0.02], [0.0, -0.05, -0.02]])
    masses = np.array([1.0, 1.0, 1.25, 1.25])
    about = lambda r: sum(mi * (ri @ ri * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(masses, r))  # noqa: E731
    body = _geometry({"dynamics.platform.mass": 4.5, "dynamics.platform.com": com,
                      "dynamics.platform.inertia": about(points).tolist()}).mass_model
    shifted = about(points + c)
    assert np.array(body.inertial_parameters()[15:]) == pytest.approx(
        [shifted[0, 0], shifted[1, 1], shifted[2, 2], shifted[0, 1], shifted[0, 2], shifted[1, 2]], abs=1e-15)


# --- refusals, each naming its field --------------------------------------------------------------

PLATFORM = "dynamics.platform"
C_TUBE = "dynamics.telescopic.C"
REFUSED = [
    # the table and its keys
    ({"dynamics": [1, 2]}, "dynamics", "expected a table"),
    ({"dynamics.mass": 3.0}, "dynamics.mass", "unknown key"),
    ({"dynamics.gravity": _DELETE}, "dynamics.gravity", "missing"),
    ({"dynamics.platform": _DELETE}, "dynamics.platform", "missing"),
    ({"dynamics.telescopic": _DELETE}, "dynamics.telescopic", "missing"),
    ({"dynamics.source": _DELETE}, "dynamics.source", "missing"),
    # source notes
    ({"dynamics.source.gravity": _DELETE}, "dynamics.source.gravity", "missing (every value needs its source)"),
    ({"dynamics.source.gravity": "guessed"}, "dynamics.source.gravity", "must be"),
    ({"dynamics.source.gravity": 1}, "dynamics.source.gravity", "must be"),
    ({"dynamics.source.platform": "assumed"}, "dynamics.source.platform", "names no value"),
    ({"dynamics.source": "assumed"}, "dynamics.source", "expected a table"),
    ({f"{C_TUBE}.source.inner_mass": _DELETE}, f"{C_TUBE}.source.inner_mass", "missing"),
    ({f"{C_TUBE}.source.inner_mass": "measured"}, f"{C_TUBE}.source.inner_mass", "must be"),
    ({f"{PLATFORM}.source.com": _DELETE}, f"{PLATFORM}.source.com", "missing"),
    ({f"{PLATFORM}.source.tool": "assumed"}, f"{PLATFORM}.source.tool", "names no value"),
    # gravity
    ({"dynamics.gravity": [0.0, -9.81]}, "dynamics.gravity", "3 numbers"),
    ({"dynamics.gravity": "down"}, "dynamics.gravity", "3 numbers"),
    ({"dynamics.gravity": [0.0, 0.0, math.nan]}, "dynamics.gravity[2]", "finite"),
    ({"dynamics.gravity": [0.0, math.inf, 0.0]}, "dynamics.gravity[1]", "finite"),
    ({"dynamics.gravity": [0.0, "0", 0.0]}, "dynamics.gravity[1]", "number"),
    ({"dynamics.gravity": [0.0, 0.0, True]}, "dynamics.gravity[2]", "number"),
    ({"dynamics.gravity": [60.0, 0.0, -90.0]}, "dynamics.gravity", "above 100"),
    ({"dynamics.gravity": [0.0, 0.0, -10 ** 400]}, "dynamics.gravity", "above 100"),
    # cart masses
    ({"dynamics.cart_mass": [10.0, 12.5]}, "dynamics.cart_mass", "3 carts"),
    ({"dynamics.cart_mass": {"q1": 1.0}}, "dynamics.cart_mass", "3 carts"),
    ({"dynamics.cart_mass": [10.0, 0.0, 13.5]}, "dynamics.cart_mass[1]", "must be positive"),
    ({"dynamics.cart_mass": [10.0, 12.5, -1.0]}, "dynamics.cart_mass[2]", "must be positive"),
    ({"dynamics.cart_mass": [math.inf, 12.5, 13.5]}, "dynamics.cart_mass[0]", "finite"),
    ({"dynamics.cart_mass": [1e5, 12.5, 13.5]}, "dynamics.cart_mass[0]", "above the sane limit"),
    # fixed links
    ({"dynamics.link_mass.A": -0.1}, "dynamics.link_mass.A", "must not be negative"),
    ({"dynamics.link_mass.B": _DELETE}, "dynamics.link_mass.B", "missing"),
    ({"dynamics.link_mass.C": 1.0}, "dynamics.link_mass.C", "telescopic"),
    ({"dynamics.link_mass.G": 1.0}, "dynamics.link_mass.G", "unknown link"),
    ({"dynamics.link_mass.E": "1"}, "dynamics.link_mass.E", "number"),
    ({"dynamics.link_mass.D": math.nan}, "dynamics.link_mass.D", "finite"),
    ({"dynamics.link_mass": [1.0, 1.0, 1.0, 1.0]}, "dynamics.link_mass", "expected a table"),
    # telescopic tubes
    ({"dynamics.telescopic.F": _DELETE}, "dynamics.telescopic.F", "missing"),
    ({"dynamics.telescopic.A": {}}, "dynamics.telescopic.A", "unknown link"),
    ({f"{C_TUBE}.mass": 1.0}, f"{C_TUBE}.mass", "unknown key"),
    ({f"{C_TUBE}.outer_mass": _DELETE}, f"{C_TUBE}.outer_mass", "missing"),
    ({f"{C_TUBE}.outer_mass": -0.5}, f"{C_TUBE}.outer_mass", "must not be negative"),
    ({f"{C_TUBE}.inner_mass": math.inf}, f"{C_TUBE}.inner_mass", "finite"),
    ({f"{C_TUBE}.outer_length": 0.0}, f"{C_TUBE}.outer_length", "must be positive"),
    ({f"{C_TUBE}.inner_length": -0.6}, f"{C_TUBE}.inner_length", "must be positive"),
    ({f"{C_TUBE}.inner_length": 25.0}, f"{C_TUBE}.inner_length", "at most 20 m"),
    ({f"{C_TUBE}.outer_length": 1.01}, f"{C_TUBE}.outer_length",
     "does not fit in link C at its shortest, 1 m (limits.actuators.q4[0])"),
    ({"dynamics.telescopic.F.inner_length": 1.2}, "dynamics.telescopic.F.inner_length",
     "does not fit in link F at its shortest, 1.15 m"),
    ({"dynamics.telescopic.C": 0.8}, "dynamics.telescopic.C", "expected a table"),
    # the platform
    ({f"{PLATFORM}.mass": 0.0}, f"{PLATFORM}.mass", "must be positive"),
    ({f"{PLATFORM}.mass": -4.5}, f"{PLATFORM}.mass", "must be positive"),
    ({f"{PLATFORM}.mass": math.nan}, f"{PLATFORM}.mass", "finite"),
    ({f"{PLATFORM}.inertia": _DELETE}, f"{PLATFORM}.inertia", "missing"),
    ({f"{PLATFORM}.com": [0.0, 0.0]}, f"{PLATFORM}.com", "3 numbers"),
    ({f"{PLATFORM}.com": [0.0, 0.0, 11.0]}, f"{PLATFORM}.com", "more than 10 m"),
    ({f"{PLATFORM}.com": [6.0, 6.0, 6.0]}, f"{PLATFORM}.com", "more than 10 m"),
    ({f"{PLATFORM}.com": [0.0, 0.0, -math.inf]}, f"{PLATFORM}.com[2]", "finite"),
    ({f"{PLATFORM}.inertia": [0.03, 0.025, 0.042]}, f"{PLATFORM}.inertia", "3x3 matrix"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.0, 0.0], [0.0, 0.025, 0.0]]}, f"{PLATFORM}.inertia", "3x3 matrix"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, 0.042]]}, f"{PLATFORM}.inertia", "3x3"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.0, 0.0], [0.0, math.nan, 0.0], [0.0, 0.0, 0.042]]},
     f"{PLATFORM}.inertia[1][1]", "finite"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.0, 0.0], [0.0, 0.025, "0"], [0.0, 0.0, 0.042]]},
     f"{PLATFORM}.inertia[1][2]", "number"),
    ({f"{PLATFORM}.inertia": [[2e3, 0.0, 0.0], [0.0, 2e3, 0.0], [0.0, 0.0, 2e3]]},
     f"{PLATFORM}.inertia[0][0]", "sane range"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.001, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, 0.042]]},
     f"{PLATFORM}.inertia", "not symmetric: [0][1] = 0.001 but [1][0] = 0.0"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.0, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, -0.042]]},
     f"{PLATFORM}.inertia[2][2]", "must not be negative"),
    ({f"{PLATFORM}.inertia": [[0.03, 0.03, 0.0], [0.03, 0.025, 0.0], [0.0, 0.0, 0.042]]},
     f"{PLATFORM}.inertia", "not positive semi-definite"),
    ({f"{PLATFORM}.inertia": [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.03]]},
     f"{PLATFORM}.inertia", "triangle inequality"),
]


@pytest.mark.parametrize("changes, field, words", REFUSED)
def test_refusals_name_the_field(changes, field, words):
    with pytest.raises(GeometryError) as error:
        _geometry(changes)
    message = str(error.value)
    assert message.startswith(f"bad.toml: {field}:"), message
    assert words in message, message


def test_a_refusal_in_a_file_names_the_file_and_field(tmp_path):
    text = DEFAULT_GEOMETRY_FILE.read_text().replace("mass = 4.5 ", "mass = -4.5 ", 1)
    path = tmp_path / "heavy.toml"
    path.write_text(text)
    with pytest.raises(GeometryError, match=r"^heavy.toml: dynamics.platform.mass: a mass must be positive"):
        load_geometry(path)


def test_the_edge_cases_that_are_accepted():
    # massless links and tubes, no gravity, a point-mass platform, a slender rod (triangle equality)
    model = _geometry({"dynamics.link_mass": {"A": 0.0, "B": 0.0, "D": 0.0, "E": 0.0},
                       f"{C_TUBE}.outer_mass": 0.0, f"{C_TUBE}.inner_mass": 0, "dynamics.gravity": [0, 0, 0],
                       f"{PLATFORM}.inertia": [[0.0] * 3] * 3}).mass_model
    assert model.link_mass == (0, 0, 0, 0) and model.platform.inertia == ((0,) * 3,) * 3
    rod = _geometry({f"{PLATFORM}.inertia": [[0.02, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.0]]}).mass_model
    assert rod.platform.inertia[2][2] == 0
    thin_plate = [[0.01, 0.0, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.03]]  # I_zz = I_xx + I_yy
    assert _geometry({f"{PLATFORM}.inertia": thin_plate}).mass_model is not None
    # a rotated plate: the triangle equality within rounding of its written decimals
    angle = 0.3
    rotation = np.array([[math.cos(angle), -math.sin(angle), 0], [math.sin(angle), math.cos(angle), 0], [0, 0, 1]])
    rotated = rotation @ np.array(thin_plate) @ rotation.T
    rotated = ((rotated + rotated.T) / 2).tolist()
    assert _geometry({f"{PLATFORM}.inertia": rotated}).mass_model is not None
    # seed and calibrated notes are accepted as on a link or a joint
    calibrated = "calibrated, sha256 " + "0" * 64 + ", currents.csv"
    model = _geometry({"dynamics.source.cart_mass": calibrated, f"{PLATFORM}.source.mass": "seed, Appendix A"})
    assert dict(model.mass_model.sources)["cart_mass"] == calibrated
    # without [limits] the tubes may be longer than the shortest length (nothing gives one)
    long = _geometry({"limits": _DELETE, f"{C_TUBE}.outer_length": 1.05}).mass_model
    assert long.tube("C").outer_length == Fraction("1.05")


def test_the_fit_counts_the_encoder_offset():
    # q4's lowest 1.00 m read by the encoder, with an offset of +0.02 m: the link is 1.02 m at its shortest
    offsets = {"q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 0.02, "q5": 0.0}
    fits = _geometry({"tracks.encoder_offset": offsets, f"{C_TUBE}.outer_length": 1.02})
    assert fits.mass_model.tube("C").outer_length == Fraction("1.02")
    with pytest.raises(GeometryError, match=r"outer_length: 1.03 m does not fit in link C at its shortest, 1.02 m "
                                            r"\(limits.actuators.q4\[0\] \+ tracks.encoder_offset.q4\)"):
        _geometry({"tracks.encoder_offset": offsets, f"{C_TUBE}.outer_length": 1.03})


# --- hostile dicts: only GeometryError -----------------------------------------------------------

def _dynamics_nodes(data, path=()):
    if isinstance(data, dict):
        for key, value in data.items():
            yield path + (key,), value
            yield from _dynamics_nodes(value, path + (key,))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield path + (index,), value
            yield from _dynamics_nodes(value, path + (index,))


DYNAMICS_NODES = list(_dynamics_nodes(DEFAULT["dynamics"]))
HOSTILE = st.one_of(st.floats(), st.integers(), st.sampled_from([10 ** 400, -(10 ** 400), 1e308, -0.0, 5e-324]),
                    st.booleans(), st.none(), st.text(max_size=3), st.lists(st.floats(), max_size=4),
                    st.dictionaries(st.one_of(st.text(max_size=2), st.integers()), st.integers(), max_size=2))


@pytest.mark.property
@settings(deadline=None)
@given(st.lists(st.tuples(st.sampled_from(range(len(DYNAMICS_NODES))), HOSTILE, st.booleans()), min_size=1,
                max_size=3))
def test_hostile_dynamics_tables_raise_only_geometry_error(edits):
    data = copy.deepcopy(DEFAULT)
    for index, value, delete in edits:
        path, _ = DYNAMICS_NODES[index]
        parent = data["dynamics"]
        try:
            for key in path[:-1]:
                parent = parent[key]
            if delete and isinstance(parent, dict):
                parent.pop(path[-1], None)
            else:
                parent[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed or replaced the way there
    try:
        model = geometry_from_dict(data, "hostile.toml").mass_model
    except GeometryError as error:
        assert str(error).startswith("hostile.toml: dynamics")
        return
    assert all(math.isfinite(v) for v in model.inertial_parameters())


# --- the drive train's table ---------------------------------------------------------------------

def _drive(tmp_path, old, new):
    assert old in DRIVE_TEXT, old
    path = tmp_path / "drive.toml"
    path.write_text(DRIVE_TEXT.replace(old, new))
    return path


ROTOR = "rotor_inertia = [6e-5, 6e-5, 6e-5, 2.5e-5, 2.5e-5]"
RATED = "rated_torque = [1.3, 1.3, 1.3, 0.64, 0.64]"
SOURCE = 'source = { rotor_inertia = "assumed",'
DRIVE_REFUSED = [
    (ROTOR, "rotor_inertia = [6e-5, 6e-5, 6e-5, 2.5e-5]", "dynamics.rotor_inertia", "expected 5 values"),
    (ROTOR, 'rotor_inertia = "small"', "dynamics.rotor_inertia", "expected 5 values"),
    (ROTOR, "rotor_inertia = [6e-5, -6e-5, 6e-5, 2.5e-5, 2.5e-5]", "dynamics.rotor_inertia[1]", "at least 0"),
    (ROTOR, "rotor_inertia = [6e-5, 6e-5, nan, 2.5e-5, 2.5e-5]", "dynamics.rotor_inertia[2]", "finite"),
    (ROTOR, "rotor_inertia = [6e-5, 6e-5, 6e-5, inf, 2.5e-5]", "dynamics.rotor_inertia[3]", "finite"),
    (ROTOR, 'rotor_inertia = [6e-5, 6e-5, 6e-5, 2.5e-5, "0"]', "dynamics.rotor_inertia[4]", "a number"),
    (ROTOR, "rotor_inertia = [6e-5, 6e-5, 6e-5, 2.5e-5, true]", "dynamics.rotor_inertia[4]", "a number"),
    (ROTOR, "rotor_inertia = [60.0, 6e-5, 6e-5, 2.5e-5, 2.5e-5]", "dynamics.rotor_inertia[0]", "sane limit"),
    (ROTOR, "rotor_inertia = [6e-5, 6e-5, 6e-5, 2.5e-5, 2.5e-5]\nbacklash = [0, 0, 0, 0, 0]", "dynamics.backlash",
     "unknown key"),
    ("viscous = [40.0, 40.0, 40.0, 20.0, 20.0]", "viscous = [40.0, 40.0, 40.0, 20.0, -20.0]", "dynamics.viscous[4]",
     "at least 0"),
    ("viscous = [40.0, 40.0, 40.0, 20.0, 20.0]", "", "dynamics.viscous", "missing"),
    ("coulomb = [10.0, 10.0, 10.0, 6.0, 6.0]", "coulomb = [-10.0, 10.0, 10.0, 6.0, 6.0]", "dynamics.coulomb[0]",
     "at least 0"),
    (RATED, "rated_torque = [1.3, 0.0, 1.3, 0.64, 0.64]", "dynamics.rated_torque[1]", "must be positive"),
    (RATED, "rated_torque = [1.3, 1.3, 1.3, 0.64, 2.0]", "dynamics.rated_torque[4]",
     "the rated torque (2.0 N m) of q5 is above its peak torque (1.9 N m)"),
    ("peak_torque = [3.8, 3.8, 3.8, 1.9, 1.9]", "peak_torque = [3.8, 3.8, 3.8, 1.9, -1.9]",
     "dynamics.peak_torque[4]", "must be positive"),
    (SOURCE, 'source = { rotor_inertia = "guessed",', "dynamics.source.rotor_inertia", "must be"),
    (SOURCE, 'source = { friction = "assumed", rotor_inertia = "assumed",', "dynamics.source.friction",
     "names no value"),
    (SOURCE + ' viscous = "assumed",', "source = {", "dynamics.source.rotor_inertia", "missing"),
]


@pytest.mark.parametrize("old, new, field, words", DRIVE_REFUSED)
def test_drive_train_refusals_name_the_field(tmp_path, old, new, field, words):
    with pytest.raises(DriveTrainError) as error:
        load_drive_train(_drive(tmp_path, old, new))
    message = str(error.value)
    assert message.startswith(f"drive.toml: {field}:"), message
    assert words in message, message


def test_drive_train_accepts_zero_friction_and_inertia_and_rated_equal_to_peak(tmp_path):
    text = DRIVE_TEXT
    for old, new in ((ROTOR, "rotor_inertia = [0, 0, 0, 0, 0]"),
                     ("viscous = [40.0, 40.0, 40.0, 20.0, 20.0]", "viscous = [0, 0, 0, 0, 0]"),
                     ("coulomb = [10.0, 10.0, 10.0, 6.0, 6.0]", "coulomb = [0.0, 0, 0, 0, -0.0]"),
                     (RATED, "rated_torque = [3.8, 3.8, 3.8, 1.9, 1.9]")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "drive.toml"
    path.write_text(text)
    dynamics = load_drive_train(path).dynamics
    assert dynamics.rotor_inertia == (0.0,) * 5 and dynamics.rated_torque == dynamics.peak_torque
    assert all(isinstance(v, float) for v in dynamics.viscous)


def test_drive_train_dynamics_not_a_table(tmp_path):
    path = tmp_path / "drive.toml"
    path.write_text("dynamics = 3\n" + DRIVE_TEXT[:DRIVE_TEXT.index("\n[dynamics]")] + "\n")
    with pytest.raises(DriveTrainError, match=r"^drive.toml: dynamics: expected a table"):
        load_drive_train(path)
