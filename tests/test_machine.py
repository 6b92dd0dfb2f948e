"""One geometry everywhere: the generated C and Python and the geometry copy beside them record
the same geometry, every consumer reads that one, and a mismatch names the files."""
import dataclasses
from fractions import Fraction

import pytest

from gantrytau.machine import machine
from gantrytau.machine import default_kernels as kernels
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry


def test_generated_code_and_its_geometry_copy_record_the_default_geometry():
    default = load_geometry(DEFAULT_GEOMETRY_FILE)
    copy = machine.generated_geometry()
    assert (copy.links, copy.home_pose) == (default.links, default.home_pose)  # the copy only adds a comment
    assert kernels.GEOMETRY_HASH == default.content_hash()
    header = (machine.GENERATED_GEOMETRY.parent / "c" / "gantrytau.h").read_text()
    assert f'#define GT_GEOMETRY_HASH "{default.content_hash()}"' in header


def test_the_c_library_reports_the_geometry_compiled_in(c_kinematics):
    from gantrytau.kinematics.c_backend import default

    assert default().library.gt_geometry_hash().decode() == kernels.GEOMETRY_HASH


def test_the_hash_follows_the_values_only():
    default = load_geometry(DEFAULT_GEOMETRY_FILE)
    assert dataclasses.replace(default, source_file="other.toml", source_text="").content_hash() == \
        default.content_hash()
    moved = dataclasses.replace(default, home_pose=(Fraction(7, 10), *default.home_pose[1:]))
    assert moved.content_hash() != default.content_hash()


def test_a_geometry_file_that_does_not_match_the_code_is_refused_naming_both(tmp_path):
    changed = tmp_path / "geometry.toml"
    changed.write_text(machine.GENERATED_GEOMETRY.read_text().replace("length = 1.25", "length = 1.26", 1))
    with pytest.raises(machine.GeometryMismatch) as error:
        machine.generated_geometry(changed)
    message = str(error.value)
    assert str(changed) in message and "generated/python/kernels.py" in message and kernels.GEOMETRY_HASH in message
    assert "gantrytau regenerate" in message


def test_the_fmu_build_reads_the_generated_geometry(tmp_path, monkeypatch):
    from gantrytau.fmu import build

    changed = tmp_path / "geometry.toml"
    changed.write_text(machine.GENERATED_GEOMETRY.read_text().replace("length = 1.25", "length = 1.26", 1))
    monkeypatch.setattr(machine, "GENERATED_GEOMETRY", changed)
    with pytest.raises(machine.GeometryMismatch, match="geometry.toml was made from geometry"):
        build.build_all(tmp_path / "fmu")
    assert not (tmp_path / "fmu").exists()
