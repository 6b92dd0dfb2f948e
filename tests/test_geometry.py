"""The geometry file: the default loads exactly; every malformed file names its field."""
import subprocess
import sys
from fractions import Fraction

import pytest

from gantrytau.geometry import DEFAULT_GEOMETRY_FILE, GeometryError, load_geometry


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

    from gantrytau.geometry import geometry_from_dict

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
