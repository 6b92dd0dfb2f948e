"""Make a source tree importable as the installed package without installing it: a folder of
symbolic links laid out as pyproject.toml's [tool.scikit-build.wheel.packages] maps the
repository's folders into `gantrytau`. The wheel build uses it to run the FMU build from the
sources (CMakeLists.txt); the tests use it to run a changed copy of the tree."""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path


def package_map(tree: Path) -> dict[str, str]:
    """Package path in the wheel ("gantrytau/derive") -> folder in the tree ("derive")."""
    with open(tree / "pyproject.toml", "rb") as handle:
        return tomllib.load(handle)["tool"]["scikit-build"]["wheel"]["packages"]


def make_import_root(tree: Path, root: Path) -> Path:
    """Write the links under root (a new folder) and return root, to go first on sys.path."""
    tree, mapping = Path(tree).resolve(), package_map(tree)
    targets = {Path(name) for name in mapping}
    holders = {parent for target in targets for parent in target.parents}  # folders other packages go into

    def link_contents(source: Path, place: Path) -> None:
        place.mkdir(parents=True, exist_ok=True)
        for item in sorted(source.iterdir()):
            relative = (place / item.name).relative_to(root)
            if item.name == "__pycache__" or relative in targets:
                continue
            if relative in holders:
                link_contents(item, place / item.name)  # a real folder, so the nested package is not written into the tree
            else:
                (place / item.name).symlink_to(item)

    for target in sorted(targets, key=lambda name: len(name.parts)):
        source = tree / mapping[target.as_posix()]
        if target in holders:
            link_contents(source, root / target)
        else:  # the whole folder, so that it resolves to the tree's own
            (root / target).parent.mkdir(parents=True, exist_ok=True)
            (root / target).symlink_to(source)
    return root


if __name__ == "__main__":
    print(make_import_root(Path(sys.argv[1]), Path(sys.argv[2])))
