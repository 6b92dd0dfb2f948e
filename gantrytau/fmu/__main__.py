"""`python -m gantrytau.fmu` (make fmu): the default machine's FMUs and, with the FMI 2 pair,
the system they make (GantryTau.ssp)."""
import argparse
from pathlib import Path

from gantrytau.fmu.build import BUILD, build_all
from gantrytau.fmu.ssp import build_ssp

parser = argparse.ArgumentParser(description="build the default machine's FMUs")
parser.add_argument("versions", nargs="*", type=int, help="FMI versions, 2 and/or 3 (default both)")
parser.add_argument("--out", type=Path, default=BUILD, help="folder for the FMUs (default build/fmu)")
arguments = parser.parse_args()
# checked here: this Python's argparse tests an empty list against choices
arguments.versions = tuple(arguments.versions or (2, 3))
if not set(arguments.versions) <= {2, 3}:
    parser.error(f"FMI versions are 2 and 3, got {' '.join(map(str, arguments.versions))}")
for path in build_all(arguments.out, versions=arguments.versions):
    print(f"wrote {path}")
if 2 in arguments.versions:  # the system of the FMI 2 pair (gantrytau/fmu/ssp.py)
    print(f"wrote {build_ssp(arguments.out)}")
