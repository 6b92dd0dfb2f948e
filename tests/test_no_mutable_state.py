"""No mutable state outside the instance: the built FMU binaries (both models, FMI 2 and 3) and
the C backend's shared library hold no writable data or BSS symbol of ours (nm), only those the
compiler's start-up files and the linker add to every shared library."""
import os
import subprocess
import zipfile

import pytest

from gantrytau.kinematics.c_backend import build_library
from gantrytau.fmu.build import BINARY_DIR, CFLAGS, build_all, fmu_path

MODELS = ("GantryTauController", "GantryTauPlant")
WRITABLE_TYPES = set("dDbBgGsS")  # data, BSS, small data, small BSS (local and global)
# const tables of pointers: the dynamic linker relocates them, but the C never writes them
READ_ONLY_AFTER_RELOCATION = ".data.rel.ro"


def writable_symbols(binary) -> dict[str, str]:
    """name -> section of every writable data or BSS symbol that nm lists in `binary`."""
    listing = subprocess.run(["nm", "--format=sysv", "--defined-only", str(binary)], capture_output=True, text=True,
                             check=True).stdout
    symbols = {}
    for line in listing.splitlines():
        fields = [field.strip() for field in line.split("|")]
        if len(fields) == 7 and fields[2] in WRITABLE_TYPES and not fields[6].startswith(READ_ONLY_AFTER_RELOCATION):
            symbols[fields[0]] = fields[6]
    return symbols


@pytest.fixture(scope="module")
def binaries(tmp_path_factory):
    """Every built FMU binary and the C backend's library: name -> file."""
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    files = {"C backend": build_library()}
    for model in MODELS:
        for fmi in (2, 3):
            member = f"binaries/{BINARY_DIR[fmi]}/{model}.so"
            with zipfile.ZipFile(fmu_path(model, fmi, folder)) as archive:
                (folder / f"{model}-fmi{fmi}.so").write_bytes(archive.read(member))
            files[f"{model} (FMI {fmi})"] = folder / f"{model}-fmi{fmi}.so"
    return files


@pytest.fixture(scope="module")
def toolchain(tmp_path_factory):
    """What the toolchain adds to every shared library (__dso_handle, completed.0, ...): the
    writable symbols of one that defines nothing writable, built with the FMUs' flags."""
    folder = tmp_path_factory.mktemp("toolchain")
    source, library = folder / "empty.c", folder / "empty.so"
    source.write_text("int empty(void) { return 0; }\n")
    subprocess.run([os.environ.get("CC", "gcc"), *CFLAGS, str(source), "-o", str(library)], check=True)
    return set(writable_symbols(library))


@pytest.mark.parametrize("name", ["C backend"] + [f"{m} (FMI {fmi})" for m in MODELS for fmi in (2, 3)])
def test_no_writable_symbol_of_ours(binaries, toolchain, name):
    ours = {symbol: section for symbol, section in writable_symbols(binaries[name]).items() if symbol not in toolchain}
    assert not ours, f"{name}: writable data or BSS outside the instance: " + ", ".join(
        f"{symbol} ({section})" for symbol, section in sorted(ours.items()))
