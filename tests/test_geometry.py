"""The geometry file: the default loads exactly; every malformed file names its field."""
import subprocess
import sys
from fractions import Fraction

import pytest

from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, GeometryError, load_geometry


def test_default_geometry_is_exact(geometry):
    assert geometry.link("D").platform_offset == (Fraction("0.1126"), 0, Fraction("-0.065"))
    assert geometry.link("A").length == Fraction("1.25")
    assert geometry.link("C").telescopic and geometry.link("C").length is None
    assert geometry.link("C").locked_length == Fraction("1.09")
    assert geometry.home_pose[:3] == (Fraction("0.6542"), Fraction("0.7964"), Fraction("1.0886"))


def _variant(tmp_path, old, new, count=1):
    text = DEFAULT_GEOMETRY_FILE.read_text()
    assert old in text, old
    path = tmp_path / "geometry.toml"
    path.write_text(text.replace(old, new, count))
    return path


MALFORMED = [
    # (text replaced, replacement, words the message must contain)
    ("[links.E]\ncart = 3", "[links.G]\ncart = 3", "links.G: unknown joint"),
    ("length = 1.09\n", "length = 0.0\n", "links.B.length: a link length must be positive"),
    ("length = 1.09\n", "length = -1.09\n", "links.B.length: a link length must be positive"),
    ("base_offset = [0.0, 0.0, 1.6]", "base_offset = [0.0, nan, 1.6]", "links.A.base_offset[1]: must be finite"),
    ("base_offset = [0.0, 0.0, 1.6]", "base_offset = [0.0, inf, 1.6]", "links.A.base_offset[1]: must be finite"),
    ("cart = 1\n", "cart = 1\ncolour = \"red\"\n", "links.A.colour: unknown key"),
    ("locked_length = 1.09\n", "locked_length = 1.09\nlength = 1.09\n", "links.C.length: link C is telescopic"),
    ("base_offset = [0.0, 0.0, 1.6]", "base_offset = [0.0, 1.6]", "links.A.base_offset: expected a list of 3"),
    ("cart = 2\ntelescopic = true", "cart = 3\ntelescopic = true", "links.C.cart: link C sits on cart 2"),
    ("length = 1.25\nsource = { platform_offset = \"assumed\"", "length = \"long\"\nsource = { platform_offset = \"assumed\"",
     "links.A.length: expected a number"),
    ("[home]", "[homes]", "homes: unknown key"),
    ("length = \"seed\" }", "length = \"guess\" }", "links.A.source.length: must be one of"),
]


@pytest.mark.parametrize("old,new,message", MALFORMED)
def test_malformed_geometry_names_the_field(tmp_path, old, new, message):
    with pytest.raises(GeometryError) as error:
        load_geometry(_variant(tmp_path, old, new))
    assert message in str(error.value)
    assert "geometry.toml" in str(error.value)


def test_missing_joint():
    import tomllib

    from gantrytau.model.geometry import geometry_from_dict

    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
    del data["links"]["E"]
    with pytest.raises(GeometryError, match="links.E: missing joint"):
        geometry_from_dict(data, "geometry.toml")


def test_not_toml(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[links.A\n")
    with pytest.raises(GeometryError, match="not valid TOML"):
        load_geometry(path)


def test_missing_file(tmp_path):
    with pytest.raises(GeometryError, match="cannot read geometry file"):
        load_geometry(tmp_path / "nowhere.toml")


def test_coincident_arm3_joints_cannot_fix_beta(tmp_path):
    path = _variant(tmp_path, "platform_offset = [-0.1126, -0.125, -0.065]", "platform_offset = [0.1126, 0.0, -0.065]")
    with pytest.raises(GeometryError, match="links.E.platform_offset: equals links.D.platform_offset"):
        load_geometry(path)


def test_regenerate_with_bad_geometry_writes_nothing(tmp_path):
    bad = _variant(tmp_path, "length = 1.09\n", "length = 0.0\n")
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", "regenerate", "--geometry", str(bad),
                             "--output", str(out)], capture_output=True, text=True)
    assert result.returncode == 2
    assert "links.B.length" in result.stderr
    assert not out.exists()


# --- sane ranges (checked at load; the model-level checks are in tests/test_hostile_geometry.py) ---

OUT_OF_RANGE = [
    ("base_offset = [0.0, 0.0, 1.6]", "base_offset = [0.0, 1e308, 1.6]",
     "links.A.base_offset[1]: 1e+308 m is outside the sane range [-10, 10] m"),
    ("base_offset = [0.0, 0.0, 1.6]", "base_offset = [0.0, 0.0, -10.5]",
     "links.A.base_offset[2]: -10.5 m is outside the sane range [-10, 10] m"),
    ("platform_offset = [0.0, 0.0, 0.065]", "platform_offset = [10.000001, 0.0, 0.065]",
     "links.A.platform_offset[0]: 10.000001 m is outside the sane range [-10, 10] m"),
    ("platform_offset = [0.0, 0.0, 0.065]", "platform_offset = [0, 0, 100000000000]",
     "links.A.platform_offset[2]: 100000000000 m is outside the sane range [-10, 10] m"),
    ("length = 1.09\n", "length = 1e308\n", "links.B.length: 1e+308 m is above the maximum link length 20.0 m"),
    ("length = 1.09\n", "length = 0.001\n", "links.B.length: 0.001 m is below the minimum link length 0.01 m"),
    ("locked_length = 1.25\n", "locked_length = 21\n",
     "links.F.locked_length: 21 m is above the maximum link length 20.0 m"),
    ("pose = [0.6542, 0.7964, 1.0886, 0.0, 0.0]", "pose = [0.6542, 0.7964, 1e6, 0.0, 0.0]",
     "home.pose[2]: 1000000.0 m is outside the sane range [-10, 10] m"),
    ("pose = [0.6542, 0.7964, 1.0886, 0.0, 0.0]", "pose = [0.6542, 0.7964, 1.0886, 3.2, 0.0]",
     "home.pose[3]: 3.2 rad is outside the sane range [-pi, pi] rad"),
    ("pose = [0.6542, 0.7964, 1.0886, 0.0, 0.0]", "pose = [0.6542, 0.7964, 1.0886, 0.0, -1e308]",
     "home.pose[4]: -1e+308 rad is outside the sane range [-pi, pi] rad"),
    ("pose = [0.6542, 0.7964, 1.0886, 0.0, 0.0]", "pose = [0.6542, 0.7964, 1.0886, 0.0, nan]",
     "home.pose[4]: must be finite, got nan"),
    ("cart = 1\n", "cart = 1.0\n", "links.A.cart: link A sits on cart 1, got 1.0"),
]


@pytest.mark.parametrize("old,new,message", OUT_OF_RANGE)
def test_out_of_range_value_names_the_field(tmp_path, old, new, message):
    with pytest.raises(GeometryError) as error:
        load_geometry(_variant(tmp_path, old, new))
    assert str(error.value) == f"geometry.toml: {message}"


def test_range_bounds_are_inclusive(tmp_path):
    import math

    from gantrytau.model.geometry import HOME_ANGLE_LIMIT, LINK_LENGTH_MAX, LINK_LENGTH_MIN, OFFSET_LIMIT

    assert (OFFSET_LIMIT, LINK_LENGTH_MIN, LINK_LENGTH_MAX) == (10, Fraction(1, 100), 20)
    assert float(HOME_ANGLE_LIMIT) == math.pi
    text = DEFAULT_GEOMETRY_FILE.read_text()
    for old, new in [("base_offset = [0.0, 0.0, 1.6]", "base_offset = [-10.0, 10, 1.6]"),
                     ("length = 1.09\n", "length = 0.01\n"), ("length = 1.09\n", "length = 20\n"),
                     ("pose = [0.6542, 0.7964, 1.0886, 0.0, 0.0]", f"pose = [10, -10, 10.0, {math.pi!r}, {-math.pi!r}]")]:
        path = tmp_path / "geometry.toml"
        path.write_text(text.replace(old, new, 1))
        load_geometry(path)


def test_non_string_keys_are_named(geometry):
    import tomllib

    from gantrytau.model.geometry import geometry_from_dict

    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
    data["links"]["A"][3] = "x"
    with pytest.raises(GeometryError, match="links.A: key 3 is not a name"):
        geometry_from_dict(data, "geometry.toml")
    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
    data[None] = {}
    with pytest.raises(GeometryError, match="top level: key None is not a name"):
        geometry_from_dict(data, "geometry.toml")
    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
    data["links"]["D"]["source"]["length"] = ["seed"]
    with pytest.raises(GeometryError, match=r"links.D.source.length: must be one of"):
        geometry_from_dict(data, "geometry.toml")


def test_regenerate_with_impossible_geometry_writes_nothing(tmp_path):
    # Loads (every value in range), but links D and F share a platform joint: the model check refuses it.
    bad = _variant(tmp_path, "platform_offset = [0.1126, 0.125, -0.065]", "platform_offset = [0.1126, 0.0, -0.065]")
    load_geometry(bad)
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "gantrytau.cli", "regenerate", "--geometry", str(bad),
                             "--output", str(out)], capture_output=True, text=True)
    assert result.returncode == 2
    assert "distinct platform joints check failed: the platform joints of links D and F" in result.stderr
    assert not out.exists()
