"""The code cites docs/model.md by section anchor ("docs/model.md#errata"): every cited anchor
exists on the page, and the old notes file is named nowhere but on the docs' history page."""
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CITATION = re.compile(r"docs/model\.md#([A-Za-z0-9_-]+)")
ANCHOR = re.compile(r"^#+ .*\{#([A-Za-z0-9_-]+)\}\s*$", re.MULTILINE)
OLD_NOTES = "NOTES" + ".md"  # spelt apart, so that this file does not name it either
MAY_NAME_THE_NOTES = {"docs/history.md"}


def _tracked_text_files():
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the tracked files cannot be listed")
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in listed.decode().split("\0"):
        path = ROOT / name
        if name and path.is_file():
            try:
                yield name, path.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                continue


def test_every_cited_section_of_the_model_page_exists():
    anchors = set(ANCHOR.findall((ROOT / "docs" / "model.md").read_text(encoding="utf-8")))
    cited = {(name, anchor) for name, text in _tracked_text_files() for anchor in CITATION.findall(text)}
    assert cited, "no file cites docs/model.md"
    missing = sorted((name, anchor) for name, anchor in cited if anchor not in anchors)
    assert not missing, f"citations of sections docs/model.md does not have: {missing}"


def test_the_old_notes_file_is_named_only_on_the_history_page():
    naming = sorted(name for name, text in _tracked_text_files()
                    if OLD_NOTES in text and name not in MAY_NAME_THE_NOTES)
    assert not naming, f"files that still cite {OLD_NOTES} (cite a section of docs/model.md): {naming}"
