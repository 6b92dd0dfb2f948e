"""The [tracks] table (issue 27 item 1, design/general-geometry.md): each track's direction and each
encoder's offset. The parser (its refusals name the field), the exact normalisation and track
frames, the hash of the ideal machine, and the symbolic model's general base joints and lengths
(structurally today's expressions for the ideal machine)."""
from __future__ import annotations

import copy
import math
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest
import sympy as sp

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.geometry_check import check_geometry_model
from gantrytau.model.geometry import (DEFAULT_GEOMETRY_FILE, IDEAL_DIRECTIONS, IDEAL_ENCODER_OFFSETS, LINK_NAMES,
                                      GeometryError, geometry_from_dict, load_geometry, track_frame, unit_direction)

ROOT = Path(__file__).resolve().parent.parent
TILTED_FILE = ROOT / "geometry" / "tilted_example.toml"
DEFAULT = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text())
IDEAL_TABLE = {"direction": {"q1": [1.0, 0.0, 0.0], "q2": [1.0, 0.0, 0.0], "q3": [1.0, 0.0, 0.0]},
               "encoder_offset": {"q1": 0.0, "q2": 0.0, "q3": 0.0, "q4": 0.0, "q5": 0.0},
               "source": {"direction": "assumed", "encoder_offset": "assumed"}}


def _with_tracks(tracks) -> dict:
    data = copy.deepcopy(DEFAULT)
    data["tracks"] = copy.deepcopy(tracks)
    return data


def _tracks(**change) -> dict:
    tracks = copy.deepcopy(IDEAL_TABLE)
    for path, value in change.items():
        *parents, leaf = path.split("__")
        table = tracks
        for key in parents:
            table = table[key]
        if value is _DELETE:
            del table[leaf]
        else:
            table[leaf] = value
    return tracks


_DELETE = object()


def test_no_table_is_the_ideal_machine():
    data = copy.deepcopy(DEFAULT)
    data.pop("tracks", None)  # the shipped geometry writes its ideal table out (test below)
    geometry = geometry_from_dict(data)
    assert geometry.directions == IDEAL_DIRECTIONS and geometry.encoder_offsets == IDEAL_ENCODER_OFFSETS
    assert geometry.ideal_tracks and geometry.tracks_along_x and geometry.tracks_source is None


def test_the_shipped_geometry_has_the_ideal_table_written_out():
    geometry = load_geometry()
    assert "[tracks]" in DEFAULT_GEOMETRY_FILE.read_text() and DEFAULT["tracks"] == IDEAL_TABLE
    assert geometry.ideal_tracks and dict(geometry.tracks_source) == IDEAL_TABLE["source"]
    without = copy.deepcopy(DEFAULT)
    del without["tracks"]
    assert geometry_from_dict(without).content_hash() == geometry.content_hash()


def test_explicit_ideal_table_keeps_the_hash():
    geometry = geometry_from_dict(_with_tracks(IDEAL_TABLE), "explicit.toml")
    assert geometry.ideal_tracks
    assert geometry.content_hash() == load_geometry().content_hash()
    assert geometry.canonical_text() == load_geometry().canonical_text()
    # [2, 0, 0] is the same direction, normalised exactly
    other = geometry_from_dict(_with_tracks(_tracks(direction__q2=[2.0, 0.0, 0.0])))
    assert other.ideal_tracks and other.content_hash() == load_geometry().content_hash()


def test_tilted_example_loads_and_hashes_differently():
    geometry = load_geometry(TILTED_FILE)
    assert not geometry.ideal_tracks and not geometry.tracks_along_x
    assert geometry.encoder_offsets == tuple(Fraction(v) for v in ("0.003", "-0.004", "0.0025", "0.002", "-0.0035"))
    assert dict(geometry.tracks_source) == {"direction": "assumed", "encoder_offset": "assumed"}
    assert geometry.content_hash() != load_geometry().content_hash()
    for k, written in enumerate(([0.9999995, 0.0008, -0.0006], [0.99999944, -0.0007, 0.0008],
                                 [0.99999938, 0.001, 0.0005])):
        d = geometry.directions[k]
        assert sum(c * c for c in d) == 1  # exactly unit
        norm = math.sqrt(sum(c * c for c in written))
        assert max(abs(float(c) - w / norm) for c, w in zip(d, written)) < 1e-15
        assert 0.9e-3 < math.acos(float(d[0])) < 1.2e-3
    # only the offsets: tracks along X, but not the ideal machine
    offsets = geometry_from_dict(_with_tracks(_tracks(encoder_offset__q4=0.002)))
    assert offsets.tracks_along_x and not offsets.ideal_tracks
    assert offsets.content_hash() != load_geometry().content_hash()


def test_exact_normalisation_and_frames():
    for value in ([1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1e-3, -5e-4], [0.98, -0.1, 0.15], [3, 0, 1]):
        d = unit_direction(tuple(value))
        assert sum(c * c for c in d) == 1
        norm = math.sqrt(sum(float(c) ** 2 for c in value))
        assert max(abs(float(c) - v / norm) for c, v in zip(d, value)) < 2e-16
        columns = track_frame(d)
        assert columns[0] == d
        for i in range(3):
            for j in range(3):
                assert sum(a * b for a, b in zip(columns[i], columns[j])) == (1 if i == j else 0)
        det = sp.Matrix([[sp.Rational(c.numerator, c.denominator) for c in col] for col in columns]).T.det()
        assert det == 1
    assert unit_direction((1.0, 0.0, 0.0)) == (1, 0, 0)
    assert track_frame((Fraction(1), Fraction(0), Fraction(0))) == ((1, 0, 0), (0, 1, 0), (0, 0, 1))


@pytest.mark.parametrize("change, field, words", [
    ({"extra": 1}, "tracks.extra", "unknown key"),
    ({"direction__q4": [1.0, 0.0, 0.0]}, "tracks.direction.q4", "unknown track"),
    ({"direction__q2": _DELETE}, "tracks.direction.q2", "missing"),
    ({"direction__q1": [1.0, 0.0]}, "tracks.direction.q1", "3 numbers"),
    ({"direction__q1": [1.0, 0.0, 0.0, 0.0]}, "tracks.direction.q1", "3 numbers"),
    ({"direction__q1": "x"}, "tracks.direction.q1", "3 numbers"),
    ({"direction__q3": [0.0, 0.0, 0.0]}, "tracks.direction.q3", "not be zero"),
    ({"direction__q3": [math.nan, 0.0, 0.0]}, "tracks.direction.q3[0]", "finite"),
    ({"direction__q3": [1.0, math.inf, 0.0]}, "tracks.direction.q3[1]", "finite"),
    ({"direction__q2": [1.0, "0", 0.0]}, "tracks.direction.q2[1]", "number"),
    ({"direction__q2": [1.0, 0.3, 0.0]}, "tracks.direction.q2", "rad from +X"),
    ({"direction__q1": [-1.0, 0.0, 0.0]}, "tracks.direction.q1", "rad from +X"),
    ({"direction__q1": [0.0, 1.0, 0.0]}, "tracks.direction.q1", "rad from +X"),
    ({"direction": [1.0, 0.0, 0.0]}, "tracks.direction", "expected a table"),
    ({"encoder_offset__q6": 0.0}, "tracks.encoder_offset.q6", "unknown actuator"),
    ({"encoder_offset__q5": _DELETE}, "tracks.encoder_offset.q5", "missing"),
    ({"encoder_offset__q5": 11.0}, "tracks.encoder_offset.q5", "sane range"),
    ({"encoder_offset__q1": math.nan}, "tracks.encoder_offset.q1", "finite"),
    ({"encoder_offset__q1": True}, "tracks.encoder_offset.q1", "number"),
    ({"source": _DELETE}, "tracks.source", "missing"),
    ({"source__direction": _DELETE}, "tracks.source.direction", "missing"),
    ({"source__direction": "guessed"}, "tracks.source.direction", "must be one of"),
    ({"source__limits": "assumed"}, "tracks.source.limits", "names no value"),
])
def test_refusals_name_the_field(change, field, words):
    with pytest.raises(GeometryError) as error:
        geometry_from_dict(_with_tracks(_tracks(**change)), "bad.toml")
    message = str(error.value)
    assert message.startswith(f"bad.toml: {field}:"), message
    assert words in message, message


def test_partial_table_and_its_sources():
    # encoder offsets alone (the directions ideal); the source names only the values given
    tracks = {"encoder_offset": IDEAL_TABLE["encoder_offset"], "source": {"encoder_offset": "assumed"}}
    assert geometry_from_dict(_with_tracks(tracks)).ideal_tracks
    tracks["source"]["direction"] = "assumed"
    with pytest.raises(GeometryError, match=r"tracks\.source\.direction: names no value"):
        geometry_from_dict(_with_tracks(tracks))
    with pytest.raises(GeometryError, match=r"^<dict>: tracks: expected a table"):
        geometry_from_dict(_with_tracks([1, 2]))


def test_arm3_triangle_across_track3():
    # D and E base joints on one line along track 3 cannot fix beta, whatever the direction
    data = _with_tracks(_tracks(direction__q3=[1.0, 0.01, 0.0]))
    data["links"]["E"]["base_offset"] = [0.0, 0.125, 0.188]
    data["links"]["D"]["base_offset"] = [0.1, 0.126, 0.188]   # b_D - b_E = (0.1, 0.001, 0) || d3
    with pytest.raises(GeometryError, match=r"links\.E\.base_offset: same position across track 3"):
        geometry_from_dict(data)


def test_symbolic_model_general_form():
    ideal = load_geometry()
    for name in LINK_NAMES:
        cart = model.CART_OF_LINK[name]
        today = model.exact_vector(ideal.link(name).base_offset) + sp.Matrix([model.CART_POSITION[cart], 0, 0])
        assert model.base_joint(ideal, name) == today  # structurally, not only equal
    assert model.link_length(ideal, "C") == model.q4 and model.link_length(ideal, "F") == model.q5
    assert model.track_frame(ideal, 3) == sp.eye(3)

    tilted = load_geometry(TILTED_FILE)
    for name in LINK_NAMES:
        cart = model.CART_OF_LINK[name]
        d = model.track_direction(tilted, cart)
        expected = (model.exact_vector(tilted.link(name).base_offset)
                    + (model.CART_POSITION[cart] + sp.Rational(str(tilted.encoder_offset(cart)))) * d)
        assert sp.expand(model.base_joint(tilted, name) - expected) == sp.zeros(3, 1)
        frame = model.track_frame(tilted, cart)
        assert frame[:, 0] == d and frame.T * frame == sp.eye(3) and frame.det() == 1
    assert model.link_length(tilted, "C") == model.q4 + sp.Rational(1, 500)
    assert model.link_length(tilted, "F") == model.q5 - sp.Rational(7, 2000)


def test_the_model_checks_pass_a_non_ideal_machine():
    check_geometry_model(load_geometry(TILTED_FILE))  # no refusal of tilted tracks any more (step 6)
    check_geometry_model(geometry_from_dict(_with_tracks(IDEAL_TABLE)))  # the explicit ideal table is fine
