"""The joint table, the mobility count from it (seed eq. 2.1-2.2, docs/model.md#erratum-2) and `gantrytau info`."""
from __future__ import annotations

import argparse
import copy
import json
import tomllib

import pytest

from gantrytau.core.errors import UserError
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, GeometryError, geometry_from_dict, load_geometry
from gantrytau.cli.studies import cmd_info
from gantrytau.cli.studies import register_info as register
from gantrytau.studies.info import machine_info
from gantrytau.model.mobility import MobilityError, configurations, mobility, telescopic_joints

DEFAULT = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())


def _geometry(change=None):
    data = copy.deepcopy(DEFAULT)
    if change is not None:
        change(data)
    return geometry_from_dict(data, "changed.toml")


def _kutzbach(n, j, f):
    return 6 * (n - 1 - j) + f


# --- the default table -------------------------------------------------------------------------

def test_default_table_is_the_seeds_count_with_erratum_2():
    geometry = load_geometry()
    kinds = [j.kind for j in geometry.joints]
    assert len(kinds) == 17
    assert (kinds.count("prismatic"), kinds.count("universal"), kinds.count("spherical")) == (5, 6, 6)
    assert sum(j.freedoms for j in geometry.joints) == 5 * 1 + 6 * 2 + 6 * 3 == 35
    assert sorted(j.actuator for j in geometry.joints if j.actuator) == ["q1", "q2", "q3", "q4", "q5"]


def test_mobility_is_5_and_3_with_the_telescopic_links_locked():
    geometry = load_geometry()
    five = mobility(geometry)
    assert (five.mobility, five.bodies, five.joints, five.freedoms) == (5, 13, 17, 35)
    assert five.legs == 6  # the seed's L: l = 6 - 6 L + sum f (eq. 2.2)
    assert 6 - 6 * five.legs + five.freedoms == 5
    assert telescopic_joints(geometry) == ("C_slide", "F_slide")
    three = mobility(geometry, locked=telescopic_joints(geometry))
    # each lock merges the link's two halves (n - 1), removes the joint (j - 1) and its freedom
    assert (three.mobility, three.bodies, three.joints, three.freedoms) == (3, 11, 15, 33)
    assert {k: m.mobility for k, m in configurations(geometry).items()} == {"5dof": 5, "3dof": 3}
    assert mobility(geometry, locked=["C_slide"]).mobility == 4


def test_locking_is_the_same_as_a_joint_with_no_freedom():
    geometry = load_geometry()
    locked = mobility(geometry, locked=("C_slide", "F_slide"))
    n, j, f = 13, 17, 35 - 2  # both joints kept, with 0 freedoms
    assert locked.mobility == _kutzbach(n, j, f)


def test_locking_an_unknown_joint_is_refused():
    with pytest.raises(MobilityError, match="locked joint 'G_slide': not in the joint table"):
        mobility(load_geometry(), locked=("G_slide",))


def test_a_geometry_without_a_joint_table_loads_and_hashes_as_before():
    data = copy.deepcopy(DEFAULT)
    del data["joints"]
    geometry = geometry_from_dict(data, "old.toml")
    assert geometry.joints is None
    assert "joint" not in geometry.canonical_text()
    assert geometry.content_hash() != load_geometry().content_hash()
    with pytest.raises(MobilityError, match="old.toml: the geometry has no joint table"):
        mobility(geometry)
    info = machine_info(geometry)
    assert info["mobility"] is None and info["joints"] is None


# --- a changed table changes the count as the formula says --------------------------------------

def test_a_platform_joint_made_universal_takes_one_freedom_off():
    geometry = _geometry(lambda d: d["joints"]["A_platform"].__setitem__("kind", "universal"))
    five = mobility(geometry)
    assert (five.bodies, five.joints, five.freedoms) == (13, 17, 34)
    assert five.mobility == _kutzbach(13, 17, 34) == 4
    assert mobility(geometry, telescopic_joints(geometry)).mobility == 2
    assert geometry.content_hash() != load_geometry().content_hash()


def test_a_link_removed_from_the_joints_removes_its_body_two_joints_and_five_freedoms():
    def remove_a(data):
        del data["joints"]["A_base"], data["joints"]["A_platform"]
    five = mobility(_geometry(remove_a))
    assert (five.bodies, five.joints, five.freedoms) == (12, 15, 30)
    assert five.mobility == _kutzbach(12, 15, 30) == 6  # one leg fewer: one constraint fewer


def test_a_telescopic_link_made_rigid_in_the_table_gives_the_locked_count():
    def rigid_c(data):
        joints = data["joints"]
        del joints["C_slide"]
        joints["C_platform"]["bodies"] = ["C_cart_half", "platform"]
    five = mobility(_geometry(rigid_c))
    assert (five.bodies, five.joints, five.freedoms) == (12, 16, 34)
    assert five.mobility == 4 == mobility(load_geometry(), locked=["C_slide"]).mobility


def test_source_notes_are_not_hashed():
    geometry = _geometry(lambda d: d["joints"]["A_base"]["source"].__setitem__("kind", "assumed"))
    assert geometry.content_hash() == load_geometry().content_hash()


# --- malformed joint tables are refused naming the field -----------------------------------------

def _set(joint, key, value):
    return lambda data: data["joints"][joint].__setitem__(key, value)


def _delete(joint, key):
    return lambda data: data["joints"][joint].__delitem__(key)


def _set_source(joint, key, value):
    return lambda data: data["joints"][joint]["source"].__setitem__(key, value)


MALFORMED = {
    "unknown kind": (_set("A_base", "kind", "ball"), "joints.A_base.kind: must be one of prismatic (1 DoF)"),
    "kind not a string": (_set("A_base", "kind", 2), "joints.A_base.kind: must be one of"),
    "kind missing": (_delete("B_platform", "kind"), "joints.B_platform.kind: missing"),
    "bodies missing": (_delete("B_platform", "bodies"), "joints.B_platform.bodies: missing"),
    "one body": (_set("A_base", "bodies", ["cart1"]), "joints.A_base.bodies: expected the two bodies"),
    "same body twice": (_set("A_base", "bodies", ["A", "A"]), "joints.A_base.bodies: a joint joins two different"),
    "body not a name": (_set("A_base", "bodies", ["cart1", 3]), "joints.A_base.bodies[1]: a body is named"),
    "unknown key": (_set("A_base", "freedoms", 2), "joints.A_base.freedoms: unknown key"),
    "unknown actuator": (_set("track1", "actuator", "q6"), "joints.track1.actuator: must be one of q1, q2"),
    "actuator on a universal joint": (_set("A_base", "actuator", "q1"),
                                      "joints.A_base.actuator: q1 drives one freedom, and a universal joint has 2"),
    "actuator twice": (_set("track2", "actuator", "q1"), "joints.track2.actuator: q1 already drives joints.track1"),
    "source missing": (_delete("A_base", "source"), "joints.A_base.source: missing"),
    "source of a value missing": (lambda d: d["joints"]["A_base"]["source"].__delitem__("kind"),
                                  "joints.A_base.source.kind: missing (every value needs its source)"),
    "bad source note": (_set_source("A_base", "kind", "guess"), 'joints.A_base.source.kind: must be "seed"'),
    "source of no value": (_set_source("A_base", "actuator", "seed"), "joints.A_base.source.actuator: names no value"),
    "joint not a table": (lambda d: d["joints"].__setitem__("A_base", "universal"), "joints.A_base: expected a table"),
    "joint badly named": (lambda d: d["joints"].__setitem__("9x", d["joints"].pop("A_base")),
                          "joints.9x: a joint is named by a letter"),
    "empty table": (lambda d: d.__setitem__("joints", {}), "joints: expected tables joints.NAME"),
    "no platform": (lambda d: [d["joints"].pop(k) for k in list(d["joints"]) if k.endswith("_platform")],
                    "joints: no joint touches the body 'platform'"),
    "loose parts": (_set("A_base", "bodies", ["hook", "eye"]), "joints.A_base.bodies: not joined to the ground"),
}


@pytest.mark.parametrize("name", MALFORMED)
def test_malformed_joint_table_is_refused_naming_the_field(name):
    change, message = MALFORMED[name]
    with pytest.raises(GeometryError) as error:
        _geometry(change)
    assert str(error.value).startswith("changed.toml: ")
    assert message in str(error.value)


def test_malformed_joint_table_in_a_file_is_refused_naming_the_field(tmp_path):
    text = DEFAULT_GEOMETRY_FILE.read_text().replace('kind = "spherical"', 'kind = "sphere"', 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(GeometryError, match=r"bad.toml: joints.A_platform.kind: must be one of"):
        load_geometry(path)


# --- machine_info and the command ---------------------------------------------------------------

def _check_info_shape(info):
    assert info["mobility"]["5dof"] == 5 and info["mobility"]["3dof"] == 3
    parts = info["mobility"]["parts"]
    assert {k: (p["bodies"], p["joints"], p["freedoms"]) for k, p in parts.items()} == {
        "5dof": (13, 17, 35), "3dof": (11, 15, 33)}
    assert parts["3dof"]["locked"] == ["C_slide", "F_slide"] == info["mobility"]["locked_in_3dof"]
    assert set(info["links"]) == set("ABCDEF")
    assert info["links"]["A"]["length"] == 1.25 and info["links"]["C"]["actuator"] == "q4"
    assert info["links"]["C"]["joints"] == ["C_base", "C_slide", "C_platform"]
    assert len(info["joints"]) == 17
    assert info["joints"][0] == {"name": "track1", "kind": "prismatic", "freedoms": 1,
                                 "bodies": ["ground", "cart1"], "actuator": "q1"}
    # the default geometry has a [limits] table (issue 14): its strokes are the actuator ranges
    assert info["strokes"]["q1"] == [-0.4, 1.65] and "[limits] table" in info["strokes_note"]
    assert info["limits"]["collision_exempt"] == ["A-C"] and len(info["limits"]["cones"]) == 12
    assert info["carts"]["3"] == {"actuator": "q3", "axis": [1.0, 0.0, 0.0], "links": ["D", "E", "F"]}
    assert info["home"]["pose"] == [0.6542, 0.7964, 1.0886, 0.0, 0.0] and info["home"]["source"] == "seed"
    assert info["sources"]["links"]["D"]["length"] == "seed"
    assert info["sources"]["joints"]["A_platform"]["kind"] == "seed, section 2.1 (docs/model.md#erratum-2)"
    assert info["sources"]["home"] == "seed"


def test_machine_info_json_shape():
    info = machine_info(load_geometry())
    _check_info_shape(info)
    assert json.loads(json.dumps(info, allow_nan=False)) == info


def _parser():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    register(sub)
    return parser


def test_cli_info_json(capsys):
    args = _parser().parse_args(["info", "--json"])
    args.machine = None
    assert args.run is cmd_info
    assert cmd_info(args) == 0
    _check_info_shape(json.loads(capsys.readouterr().out))


def test_cli_info_text(capsys):
    args = _parser().parse_args(["info"])
    args.machine = None
    assert cmd_info(args) == 0
    out = capsys.readouterr().out
    assert "5-DoF: l = 6 (13 - 1 - 17) + 35 = 5" in out
    assert "3-DoF, C_slide and F_slide locked: l = 6 (11 - 1 - 15) + 33 = 3" in out
    assert "5 prismatic x 1 + 6 universal x 2 + 6 spherical x 3 = 35 freedoms" in out
    # the default geometry has a [limits] table (issue 14): its ranges, cones and radii are listed
    assert "actuator ranges (m): q1 [-0.4, 1.65]" in out and "exempt pairs: A-C" in out


def test_cli_info_on_a_missing_machine_folder_is_a_user_error(tmp_path):
    args = _parser().parse_args(["info"])
    args.machine = str(tmp_path / "nowhere")
    with pytest.raises(UserError):
        cmd_info(args)


# --- tilted tracks and encoder offsets (issue 27 item 1, design/general-geometry.md) --------------

TILTED_FILE = DEFAULT_GEOMETRY_FILE.parent / "tilted_example.toml"


def test_the_default_tracks_are_ideal_in_the_json():
    tracks = machine_info(load_geometry())["tracks"]
    assert tracks["ideal"] is True
    assert tracks["direction"] == {name: [1.0, 0.0, 0.0] for name in ("q1", "q2", "q3")}
    assert tracks["encoder_offset"] == {f"q{i}": 0.0 for i in range(1, 6)}


def test_machine_info_of_tilted_tracks_gives_each_axis_and_offset():
    geometry = load_geometry(TILTED_FILE)
    info = machine_info(geometry)
    tracks = info["tracks"]
    assert tracks["ideal"] is False
    assert tracks["source"] == {"direction": "assumed", "encoder_offset": "assumed"} == info["sources"]["tracks"]
    assert tracks["encoder_offset"] == {"q1": 0.003, "q2": -0.004, "q3": 0.0025, "q4": 0.002, "q5": -0.0035}
    # the file's direction of track 3, normalised exactly on load: within 1e-15 of the float normal
    given = [0.99999938, 0.001, 0.0005]
    norm = sum(v * v for v in given) ** 0.5
    assert max(abs(a - b / norm) for a, b in zip(tracks["direction"]["q3"], given)) < 1e-15
    for cart in ("1", "2", "3"):
        axis = info["carts"][cart]["axis"]
        assert axis == tracks["direction"][f"q{cart}"] and abs(sum(v * v for v in axis) - 1.0) < 1e-15
        assert axis != [1.0, 0.0, 0.0]
    assert json.loads(json.dumps(info, allow_nan=False)) == info


def test_info_text_shows_the_axes_only_when_not_ideal():
    from gantrytau.studies.info import format_info

    tilted = format_info(machine_info(load_geometry(TILTED_FILE)))
    assert "carts, along their tracks (unit directions):" in tilted
    assert "cart 3 (q3: D E F) along (0.999999375, 0.001000000, 0.000500000)" in tilted
    assert "q1 +3, q2 -4, q3 +2.5, q4 +2, q5 -3.5" in tilted
    default = format_info(machine_info(load_geometry()))
    assert "carts, along X: cart 1 (q1: A), cart 2 (q2: B C), cart 3 (q3: D E F)" in default
    assert "encoder offsets" not in default


# --- the mass model and the drive train's dynamics (issue 28 item 1, docs/model.md#mass-model) ----

def test_machine_info_shows_the_mass_model_and_the_drive_dynamics():
    from gantrytau.model.drive_train import load_drive_train

    geometry, drive = load_geometry(), load_drive_train()
    info = machine_info(geometry, drive)
    dynamics = info["dynamics"]
    assert dynamics["gravity"] == [0.0, 0.0, -9.81]
    assert dynamics["cart_mass"] == [10.0, 12.5, 13.5]
    assert dynamics["link_mass"] == {"A": 1.0, "B": 0.95, "D": 1.0, "E": 1.0}
    assert dynamics["telescopic"]["C"] == {"outer_mass": 0.8, "outer_length": 0.7, "inner_mass": 0.5,
                                           "inner_length": 0.6, "source": {"outer_mass": "assumed",
                                                                           "outer_length": "assumed",
                                                                           "inner_mass": "assumed",
                                                                           "inner_length": "assumed"}}
    assert dynamics["telescopic"]["F"]["outer_mass"] == 0.88
    platform = dynamics["platform"]
    assert platform["mass"] == 4.5 and platform["com"] == [0.0, 0.0, -0.04]
    assert platform["inertia"] == [[0.03, 0.0, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, 0.042]]
    assert platform["source"] == {"mass": "assumed", "com": "assumed", "inertia": "assumed"}
    assert dynamics["source"] == {"gravity": "assumed", "cart_mass": "assumed", "link_mass": "assumed"}
    assert dynamics["inertial_parameters"] == list(geometry.mass_model.inertial_parameters())
    assert len(dynamics["inertial_parameter_names"]) == 21 and dynamics["tube_lengths"] == [0.7, 0.6, 0.8, 0.7]
    train = dynamics["drive_train"]
    assert train["rotor_inertia"] == [6e-5, 6e-5, 6e-5, 2.5e-5, 2.5e-5]
    assert train["viscous"] == [40.0, 40.0, 40.0, 20.0, 20.0] and train["coulomb"] == [10.0, 10.0, 10.0, 6.0, 6.0]
    assert train["rated_torque"] == [1.3, 1.3, 1.3, 0.64, 0.64] and train["peak_torque"] == [3.8, 3.8, 3.8, 1.9, 1.9]
    assert train["source"]["peak_torque"] == "assumed"
    # every source note of the dynamics, under "sources" too
    sources = info["sources"]["dynamics"]
    assert sources["mass_model"]["telescopic"]["F"]["inner_length"] == "assumed"
    assert sources["mass_model"]["platform"]["inertia"] == "assumed"
    assert sources["drive_train"] == train["source"]
    assert json.loads(json.dumps(info, allow_nan=False)) == info


def test_machine_info_dynamics_is_null_without_the_tables():
    from gantrytau.model.drive_train import load_drive_train

    data = copy.deepcopy(DEFAULT)
    del data["dynamics"]
    geometry = geometry_from_dict(data, "old.toml")
    info = machine_info(geometry)
    assert info["dynamics"] is None and info["sources"]["dynamics"] is None
    # the drive train's table alone: the mass model's keys are null
    alone = machine_info(geometry, load_drive_train())["dynamics"]
    assert alone["gravity"] is None and alone["platform"] is None and alone["inertial_parameters"] is None
    assert alone["drive_train"]["peak_torque"][0] == 3.8
    # the mass model alone (no drive train given)
    assert machine_info(load_geometry())["dynamics"]["drive_train"] is None


def test_cli_info_json_and_text_show_the_dynamics(capsys):
    args = _parser().parse_args(["info", "--json"])
    args.machine = None
    assert cmd_info(args) == 0
    dynamics = json.loads(capsys.readouterr().out)["dynamics"]
    assert dynamics["cart_mass"] == [10.0, 12.5, 13.5] and dynamics["drive_train"]["rated_torque"][3] == 0.64
    args = _parser().parse_args(["info"])
    args.machine = None
    assert cmd_info(args) == 0
    out = capsys.readouterr().out
    assert "mass model (docs/model.md#mass-model), gravity (0, 0, -9.81) m/s^2, sources: assumed" in out
    assert "  carts 10, 12.5, 13.5 kg; links A 1, B 0.95, D 1, E 1 kg (uniform slender rods)" in out
    assert "C outer 0.8 kg x 0.7 m, inner 0.5 kg x 0.6 m; F outer 0.88 kg x 0.8 m, inner 0.53 kg x 0.7 m" in out
    assert "platform 4.5 kg, centre of mass (0, 0, -0.04) m from the TCP, inertia diag (0.03, 0.025, 0.042)" in out
    assert "motor torque rated/peak (N m): 1.3/3.8, 1.3/3.8, 1.3/3.8, 0.64/1.9, 0.64/1.9" in out
    # after the home pose, before the kernels (the guides grep the lines around them)
    assert out.index("home: X") < out.index("mass model") < out.index("generated kernels")


def test_info_text_without_the_tables():
    from gantrytau.studies.info import format_info

    data = copy.deepcopy(DEFAULT)
    del data["dynamics"]
    text = format_info(machine_info(geometry_from_dict(data, "old.toml")))
    assert "mass model: none (the geometry has no [dynamics] table, the drive train none either)" in text
    tilted = format_info(machine_info(load_geometry(TILTED_FILE)))
    assert "mass model: none" in tilted
    # an inertia with products of inertia is shown whole
    data = copy.deepcopy(DEFAULT)
    data["dynamics"]["platform"]["inertia"] = [[0.03, 0.001, 0.0], [0.001, 0.025, 0.0], [0.0, 0.0, 0.042]]
    text = format_info(machine_info(geometry_from_dict(data, "products.toml")))
    assert "inertia [(0.03, 0.001, 0), (0.001, 0.025, 0), (0, 0, 0.042)] kg m^2" in text
