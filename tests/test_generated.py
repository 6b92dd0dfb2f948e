"""generated/ is what the pipeline produces, byte for byte, and the C is strict and clean."""
import difflib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gantrytau.machine.machine import RUNTIME_INCLUDES, RUNTIME_SOURCES

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
KERNELS_HEADER = GENERATED / "c" / "gantrytau_kernels.h"
RUNTIME = ROOT / "runtime" / "c"
C_SOURCES = [RUNTIME / name for name in RUNTIME_SOURCES]
C_FILES = C_SOURCES + [RUNTIME / name for name in RUNTIME_INCLUDES] + sorted((GENERATED / "c").glob("*.h"))
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wshadow", "-O2"]
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]


def _regenerate(destination: Path, hash_seed: str) -> None:
    env = dict(os.environ, PYTHONHASHSEED=hash_seed)
    subprocess.run([sys.executable, "-m", "gantrytau.cli", "regenerate", "--output", str(destination)],
                   check=True, capture_output=True, env=env)


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and "__pycache__" not in p.parts}


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    trees = []
    for seed in ("0", "12345"):
        out = tmp_path_factory.mktemp(f"generated-{seed}")
        _regenerate(out, seed)
        trees.append(_tree(out))
    return trees


def test_regeneration_is_byte_identical_across_hash_seeds(regenerated):
    assert regenerated[0] == regenerated[1]


def test_checked_in_tree_is_up_to_date(regenerated):
    checked_in = _tree(GENERATED)
    assert sorted(checked_in) == sorted(regenerated[0])
    for name, data in regenerated[0].items():
        if checked_in[name] != data:
            diff = "".join(difflib.unified_diff(checked_in[name].decode().splitlines(True),
                                                data.decode().splitlines(True), f"generated/{name}", "regenerated"))
            pytest.fail(f"generated/{name} is stale; run `make regenerate`.\n{diff[:4000]}")


def test_generated_files_carry_no_dates_or_versions(regenerated):
    import re
    for name, data in regenerated[0].items():
        text = data.decode()
        assert "Do not edit by hand" in text
        assert not re.search(r"20\d\d-\d\d-\d\d|\d\d:\d\d:\d\d|sympy \d|version", text, re.IGNORECASE), name


def test_op_counts_are_reported_and_small():
    import re
    text = KERNELS_HEADER.read_text()
    pattern = r"\n \* (\d+) operations after CSE\. \*/\nstatic (?:inline )?void gt_kernel_(\w+)"
    counts = {name: int(n) for n, name in re.findall(pattern, text)}
    assert set(counts) == {"w_poly_coefficients", "arm3_coefficients", "arm3_equations", "actuators", "jacobians",
                           "constraints", "constraints_dq", "link_velocities", "joints"}
    # expanded into monomials, as the seed's Appendix A did, the coefficients cost 2,283 (make bench)
    assert counts["w_poly_coefficients"] < 300


@pytest.mark.parametrize("defines", [[], ["-DGT_HAS_LIMITS=0"]], ids=["limits", "no-limits"])
@pytest.mark.parametrize("compiler", COMPILERS)
@pytest.mark.parametrize("source", C_SOURCES, ids=lambda p: p.name)
def test_c_compiles_strictly(tmp_path, source, compiler, defines):
    subprocess.run([compiler, *STRICT, *defines, "-I", str(GENERATED / "c"), "-c", str(source), "-o",
                    str(tmp_path / "out.o")], check=True)


def test_every_runtime_file_is_listed():
    """Every file of runtime/c is a translation unit or included by one (RUNTIME_SOURCES,
    RUNTIME_INCLUDES: hashed into the library's name, copied into machine folders and FMUs), or
    the flags file; and each part is included by one translation unit (gantrytau.c its parts,
    gantrytau_batch.c its threads)."""
    listed = {*RUNTIME_SOURCES, *RUNTIME_INCLUDES, "cflags.txt"}
    assert {p.name for p in RUNTIME.iterdir() if p.is_file()} == listed
    units = {name: (RUNTIME / name).read_text() for name in RUNTIME_SOURCES}
    for name in RUNTIME_INCLUDES:
        including = [unit for unit, text in units.items() if f'#include "{name}"' in text]
        assert len(including) == 1, (name, including)
    assert '#include "gantrytau_threads.inc"' in units["gantrytau_batch.c"]


@pytest.mark.parametrize("source", C_FILES, ids=lambda p: p.name)
def test_no_malloc_io_or_mutable_globals(source):
    text = source.read_text()
    for forbidden in ("malloc", "calloc", "realloc", "free(", "printf", "FILE", "stdio.h", "stdlib.h"):
        assert forbidden not in text, forbidden
    for line in text.splitlines():
        if line.startswith("static ") and "(" not in line:
            assert line.startswith("static const "), line


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_clean_under_asan_and_ubsan(tmp_path):
    binary = tmp_path / "sanitize_driver"
    subprocess.run(["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                    "-fno-omit-frame-pointer", "-I", str(GENERATED / "c"), str(ROOT / "tests" / "c" / "sanitize_driver.c"),
                    *map(str, C_SOURCES), "-lm", "-pthread", "-o", str(binary)], check=True)
    result = subprocess.run([str(binary)], capture_output=True, text=True,
                            env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1"))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all outputs finite" in result.stdout
    assert "runtime error" not in result.stderr
