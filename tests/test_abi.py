"""The interface table (gantrytau/core/abi.py) is the one source of the C headers and the ctypes
binding: the compiler's layouts and values equal the binding's, and a capacity changed in the
table alone, then regenerated, leaves every test green."""
import ctypes
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from gantrytau.core import abi
from gantrytau.kinematics.c_backend import GENERATED_C, STRUCTURES

ROOT = Path(__file__).resolve().parent.parent


def _c_report(tmp_path) -> dict[str, int]:
    """name -> value as the C compiler sees it: sizes and offsets of every struct field, the
    capacities and the enumerators, from a program that includes the generated headers."""
    lines = []
    for structs in abi.STRUCTS.values():
        for struct in structs:
            lines.append(f'    printf("sizeof {struct.name} %zu\\n", sizeof({struct.name}));')
            for f in struct.fields:
                lines.append(f'    printf("offsetof {struct.name}.{f.name} %zu\\n", offsetof({struct.name}, {f.name}));')
    for constants in abi.CAPACITIES.values():
        for c in constants:
            lines.append(f'    printf("GT_{c.name} %d\\n", (int)GT_{c.name});')
    for _, prefix, members in abi.ENUMS["gantrytau.h"]:
        for m in members:
            name = f"GT_{prefix}{m.name.upper()}"
            lines.append(f'    printf("{name} %d\\n", (int){name});')
    source = tmp_path / "report.c"
    includes = "".join(f'#include "{header}"\n' for header in abi.HEADERS)
    source.write_text('#include <stddef.h>\n#include <stdio.h>\n' + includes + '\nint main(void)\n{\n'
                      + "\n".join(lines) + "\n    return 0;\n}\n")
    binary = tmp_path / "report"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Werror", "-I", str(GENERATED_C), str(source), "-o", str(binary)],
                   check=True)
    output = subprocess.run([str(binary)], capture_output=True, text=True, check=True).stdout
    return {" ".join(line.split()[:-1]): int(line.split()[-1]) for line in output.splitlines()}


def test_struct_layouts_equal_the_compilers(tmp_path):
    report = _c_report(tmp_path)
    for structs in abi.STRUCTS.values():
        for struct in structs:
            binding = STRUCTURES[struct.name]
            assert ctypes.sizeof(binding) == report[f"sizeof {struct.name}"], struct.name
            for f in struct.fields:
                assert getattr(binding, f.name).offset == report[f"offsetof {struct.name}.{f.name}"], f.name


def test_capacities_and_enumerators_equal_the_table(tmp_path):
    report = _c_report(tmp_path)
    for constants in abi.CAPACITIES.values():
        for c in constants:
            assert report[f"GT_{c.name}"] == c.value == getattr(abi, c.name)
    assert [report[f"GT_{m.name.upper()}"] for m in abi.STATUSES] == list(range(len(abi.STATUS_NAMES)))
    assert {m.value: report[f"GT_LINK_{m.name.upper()}"] for m in abi.LINKS} == {m.value: m.value for m in abi.LINKS}


def test_status_and_link_names_come_from_the_table(c_kinematics):
    from gantrytau.kinematics.c_backend import default

    library = default().library
    assert [library.gt_status_name(code).decode() for code in range(len(abi.STATUS_NAMES))] == list(abi.STATUS_NAMES)
    assert library.gt_status_name(len(abi.STATUS_NAMES)).decode() == "unknown"
    labels = {m.value: m.label for m in abi.LINKS}
    assert {code: library.gt_link_name(code).decode() for code in labels} == labels


def _source_tree() -> list[str]:
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout.splitlines()
    return [name for name in listed if (ROOT / name).is_file()]


# the tests a changed path capacity reaches: every struct layout and value against the compiler
# (gt_path among them), the C built strictly, the planner in C and Python and the path validation
# at its limit, their property test, and the controller FMU (its state holds a planned path)
CAPACITY_TESTS = ("test_abi.py", "test_generated.py", "test_planner.py", "test_plan_cli.py", "test_hostile_io.py",
                  "test_hostile_kinematics.py", "test_fmu.py")


@pytest.mark.skipif(os.environ.get("GANTRYTAU_CAPACITY_COPY") == "1", reason="runs inside the capacity test")
def test_a_capacity_changed_in_the_table_alone_leaves_every_test_green(tmp_path):
    """The planner's point capacity 256 -> 512 in gantrytau/core/abi.py only, regenerate, then
    the tests it reaches (CAPACITY_TESTS) in that copy (before the table, this segfaulted in the
    C-planner test)."""
    tree = tmp_path / "tree"
    for name in _source_tree():
        target = tree / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    table = tree / "gantrytau" / "core" / "abi.py"
    text = table.read_text()
    assert text.count("PATH_MAX_POINTS = 256 ") == 1
    table.write_text(text.replace("PATH_MAX_POINTS = 256 ", "PATH_MAX_POINTS = 512 "))
    # a venv of its own whose path is the copied tree (its import path is its file path) and then the dependencies: the editable
    # install's import hook (a .pth file of this venv) would serve this checkout instead
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = [str(venv / "bin" / "python")]
    purelib = subprocess.run([*python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    site_packages = [p for p in sys.path if p.endswith("site-packages")]
    Path(purelib, "gantrytau_copy.pth").write_text("\n".join([str(tree), *site_packages]) + "\n")
    # the tests' other tools (fmutool) and shared libraries (tbb for ecospy): none imports gantrytau
    for kind in ("bin", "lib"):
        for item in (Path(sys.prefix) / kind).iterdir():
            if not (venv / kind / item.name).exists():
                (venv / kind / item.name).symlink_to(item)
    # run from a folder without a gantrytau/ of its own, so only the copied tree provides it
    env = dict(os.environ, GANTRYTAU_CAPACITY_COPY="1", GANTRYTAU_CACHE=str(tmp_path / "cache"))
    env.pop("PYTHONPATH", None)
    probe = subprocess.run([*python, "-c", "import gantrytau.derive.kernel_expressions as k, gantrytau.core.abi as a; "
                            "print(k.__file__, a.__file__, a.PATH_MAX_POINTS)"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, check=True).stdout.split()
    assert all(str(tmp_path) in name for name in probe[:2]) and probe[2] == "512", probe
    subprocess.run([*python, "-m", "gantrytau.cli", "regenerate"], cwd=tmp_path, env=env, check=True,
                   capture_output=True)
    assert "#define GT_PATH_MAX_POINTS 512" in (tree / "generated" / "c" / "gantrytau_path.h").read_text()
    result = subprocess.run([*python, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                             *(str(tree / "tests" / name) for name in CAPACITY_TESTS)],
                            cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    passed = re.search(r"(\d+) passed", result.stdout)
    assert passed and int(passed.group(1)) >= 200 and " failed" not in result.stdout, result.stdout[-2000:]
