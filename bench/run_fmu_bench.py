"""make bench: build the controller FMU's sources with bench/bench_fmu.c and time its doStep."""
import subprocess
import sys
import zipfile
from pathlib import Path

from fmpy import read_model_description

from gantrytau.core.compiler import CFLAGS
from gantrytau.fmu.build import BUILD, build_all, fmi_headers, fmu_path


def main() -> None:
    build_all(BUILD, versions=(2,), only_if_stale=True)
    fmu = fmu_path("GantryTauController", 2)
    work = BUILD.parent / "bench_fmu"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(work)
    description = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in description.modelVariables}
    binary = work / "bench_fmu"
    sources = sorted(str(p) for p in (work / "sources").glob("*.c"))
    # the flags that decide what the library computes, not the shared library's (-fPIC -shared): a program
    subprocess.run(["gcc", *CFLAGS, "-Wall", "-Wextra", "-Werror", "-I", str(work / "sources"),
                    "-I", str(fmi_headers()), "-I", "bench", "bench/bench_fmu.c", *sources, "-lm", "-o", str(binary)],
                   check=True)
    args = [str(binary), str((work / "resources").resolve()), description.guid]
    args += [str(vr[f"q_meas[{i}]"]) for i in range(1, 6)] + [str(vr[f"q_ref[{i}]"]) for i in range(1, 6)]
    sys.exit(subprocess.run(args).returncode)


if __name__ == "__main__":
    main()
