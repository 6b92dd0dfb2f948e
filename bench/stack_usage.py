"""Worst-case stack of each public C function (its own frame plus the deepest chain of the
library's frames it calls, from gcc -fcallgraph-info=su at -O2; libm's frames not counted),
and the size of the structs a caller owns. Part of `make bench`; README quotes it."""
import ctypes
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from gantrytau.core import abi
from gantrytau.core.compiler import LIBRARY_CFLAGS
from gantrytau.kinematics.c_backend import C_SOURCES, GENERATED_C, STRUCTURES

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"\\]+)\\n[^"]*?\\n(\d+) bytes')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def call_graph(folder: Path):
    subprocess.run(["gcc", *LIBRARY_CFLAGS, "-fcallgraph-info=su", "-I", str(GENERATED_C), "-c",
                    *map(str, C_SOURCES)], cwd=folder, check=True)
    frames, calls = {}, {}
    for graph in sorted(folder.glob("*.ci")):
        text = graph.read_text()
        for title, name, size in NODE.findall(text):
            frames[title] = (name, int(size))
        for source, target in EDGE.findall(text):
            calls.setdefault(source, set()).add(target)
    return frames, calls


def worst_stack(title, frames, calls, path=()):
    if title not in frames or title in path:  # outside the library, or a cycle (there are none)
        return 0
    callees = calls.get(title, ())
    return frames[title][1] + max((worst_stack(c, frames, calls, path + (title,)) for c in callees), default=0)


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        frames, calls = call_graph(Path(folder))
    by_name = {name: title for title, (name, _) in frames.items()}
    print("worst-case stack of each C entry point (gcc -O2, libm not counted):")
    for header, functions in abi.FUNCTIONS.items():
        for function in functions:
            title = by_name.get(function.name)
            if title is None:
                sys.exit(f"{function.name}: not in the call graph")
            print(f"  {function.name:20s} {worst_stack(title, frames, calls):7d} bytes")
    for name, struct in sorted(STRUCTURES.items()):
        print(f"  sizeof({name}) {ctypes.sizeof(struct):>{max(1, 20 - len(name))}d} bytes")


if __name__ == "__main__":
    main()
