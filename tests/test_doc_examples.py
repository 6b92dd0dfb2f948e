"""Every example of the README and the documentation site runs, and shows what it prints.

The examples are the fenced blocks of README.md and docs/**/*.md:

- ```console: lines starting with "$ " are commands (a line ending in "\\" continues), the lines
  after one, up to the next "$ ", what it prints (stdout and stderr, as a terminal shows them),
  compared as doctest does with ELLIPSIS: "..." stands for anything. Each command must exit 0,
  so an example of a failing command shows its status itself (`...; echo "exit $?"`).
- ```sh: a script, run with `set -e -o pipefail`; its output is not compared.
  (A console line runs as typed, without them: `... | head -3` may end its writer early.)
- ```python: executed; the python blocks of one page share one namespace, in order.

Every block of a page runs in that page's own temporary working directory, in order (a test
that needs an earlier block of its page runs it first), with this checkout's .venv/bin first on
PATH, so `gantrytau` is the command a user of the checkout runs, and shipped paths and
geometries are reached by name (`gantrytau plan short_path`).

A block that is not to run is written in another language (```text, ```toml), or carries the
marker `<!-- doc-test: skip REASON -->` on the line before its fence: such blocks are reported
as skipped tests with their reason, and test_skipped_examples_are_few holds how many there may
be. A fence in a language this file does not know fails, so that no example escapes by its
spelling (```bash, ```shell).
"""
from __future__ import annotations

import contextlib
import doctest
import io
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
RUNNABLE = {"console", "sh", "python"}
NOT_RUN = {"text", "toml", "csv", "json", "c", "cmake", "xml"}  # shown, never run
SKIP_MARKER = re.compile(r"<!--\s*doc-test:\s*skip\s+(?P<reason>.*?)\s*-->")
FENCE = re.compile(r"^(?P<indent> *)```(?P<lang>[\w+-]*)\s*$")
MAX_SKIPPED = 6
COMMAND_TIMEOUT = 120  # s: a hung command fails its example instead of the suite


@dataclass
class Block:
    page: Path
    line: int  # of the opening fence, 1-based
    lang: str
    text: str
    skip_reason: str | None = None

    @property
    def where(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks_of(page: Path) -> list[Block]:
    lines = page.read_text(encoding="utf-8").splitlines()
    found, i = [], 0
    while i < len(lines):
        opening = FENCE.match(lines[i])
        if not opening:
            i += 1
            continue
        indent, lang, start = opening["indent"], opening["lang"], i
        i += 1
        body = []
        while i < len(lines) and lines[i].strip() != "```":
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i].lstrip())
            i += 1
        i += 1
        marker = SKIP_MARKER.search(lines[start - 1]) if start > 0 else None
        found.append(Block(page, start + 1, lang, "\n".join(body) + "\n", marker["reason"] if marker else None))
    return found


ALL_BLOCKS = [block for page in PAGES for block in blocks_of(page)]
EXAMPLES = [block for block in ALL_BLOCKS if block.lang in RUNNABLE]
SKIPPED = [block for block in EXAMPLES if block.skip_reason is not None]


def venv_bin() -> Path:
    candidate = ROOT / ".venv" / "bin"
    return candidate if (candidate / "gantrytau").exists() else Path(sys.executable).parent


def environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{venv_bin()}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env["COLUMNS"] = "100"  # argparse's help is wrapped to it
    env.pop("PYTHONPATH", None)
    return env


def console_steps(text: str) -> list[tuple[str, str]]:
    """(command, expected output) for each "$ " line of a console block."""
    steps: list[tuple[str, list[str]]] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("$ "):
            command = line[2:]
            while command.endswith("\\") and i + 1 < len(lines):
                i += 1
                command = command[:-1] + "\n" + lines[i]
            steps.append((command, []))
        elif steps:
            steps[-1][1].append(line)
        else:
            raise AssertionError(f"console block: output before any '$ ' command: {line!r}")
        i += 1
    return [(command, "\n".join(output).rstrip() + "\n" if any(output) else "") for command, output in steps]


CHECKER = doctest.OutputChecker()


def matches(expected: str, got: str) -> bool:
    return CHECKER.check_output(expected, got, doctest.ELLIPSIS)


@dataclass
class Page:
    """A page's examples, run in order in one working directory and one Python namespace."""
    blocks: list[Block]
    folder: Path
    namespace: dict = field(default_factory=lambda: {"__name__": "__doc_example__"})
    done: dict[int, BaseException | None] = field(default_factory=dict)

    def run_through(self, index: int) -> None:
        for i in range(index + 1):
            if i not in self.done:
                try:
                    self._run(self.blocks[i])
                    self.done[i] = None
                except BaseException as error:  # noqa: BLE001 (kept, and raised for its own test)
                    self.done[i] = error
        if self.done[index] is not None:
            raise self.done[index]
        for i in range(index):
            if self.done[i] is not None:
                pytest.fail(f"an earlier example of this page, which this one may need, failed: "
                            f"{self.blocks[i].where}", pytrace=False)

    def _run(self, block: Block) -> None:
        if block.skip_reason is not None:
            return
        if block.lang == "python":
            self._python(block)
        elif block.lang == "sh":
            self._shell(block.text, block, expected=None)
        else:
            for command, expected in console_steps(block.text):
                self._shell(command, block, expected)

    def _shell(self, script: str, block: Block, expected: str | None) -> None:
        # a script stops at its first failing command; a console line is one command, as typed
        options = ["-e", "-o", "pipefail"] if expected is None else []
        run = subprocess.run(["bash", *options, "-c", script], cwd=self.folder, env=environment(),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             timeout=COMMAND_TIMEOUT)
        shown = f"{block.where}: $ {script}\n--- printed (exit {run.returncode}):\n{run.stdout}"
        if run.returncode != 0:
            pytest.fail(shown, pytrace=False)
        if expected is not None and not matches(expected, run.stdout):
            pytest.fail(f"{shown}--- expected:\n{expected}", pytrace=False)

    def _python(self, block: Block) -> None:
        # padded so that a traceback names the line in the page
        code = compile("\n" * block.line + block.text, str(block.page.relative_to(ROOT)), "exec")
        here = os.getcwd()
        os.chdir(self.folder)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                exec(code, self.namespace)  # noqa: S102 (the documentation's own example)
        finally:
            os.chdir(here)


@pytest.fixture(scope="module")
def pages():
    folder = Path(tempfile.mkdtemp(prefix="gantrytau-doc-examples-"))
    made: dict[Path, Page] = {}

    def page_of(block: Block) -> Page:
        if block.page not in made:
            work = folder / str(len(made))
            work.mkdir()
            made[block.page] = Page([b for b in EXAMPLES if b.page == block.page], work)
        return made[block.page]

    yield page_of
    shutil.rmtree(folder, ignore_errors=True)


@pytest.mark.parametrize("block", EXAMPLES, ids=[block.where for block in EXAMPLES])
def test_example(block, pages):
    if block.skip_reason is not None:
        pytest.skip(f"not run: {block.skip_reason}")
    page = pages(block)
    page.run_through(page.blocks.index(block))


def test_skipped_examples_are_few():
    """Skipping cannot spread silently: each skipped example has a reason, and there are few."""
    listed = "\n".join(f"{block.where}: {block.skip_reason}" for block in SKIPPED)
    assert all(block.skip_reason for block in SKIPPED), listed
    assert len(SKIPPED) <= MAX_SKIPPED, f"{len(SKIPPED)} examples skipped (at most {MAX_SKIPPED}):\n{listed}"
    print(f"{len(EXAMPLES) - len(SKIPPED)} examples run, {len(SKIPPED)} skipped:\n{listed}")


def test_every_fence_is_known():
    """A fence in an unknown language (```bash, or none) would be an example nobody runs."""
    unknown = [f"{block.where}: ```{block.lang}" for block in ALL_BLOCKS
               if block.lang not in RUNNABLE | NOT_RUN]
    assert not unknown, "fences this test neither runs nor knows as not run:\n" + "\n".join(unknown)
    assert len(EXAMPLES) >= 20  # the README's tour and the guides' examples were found


def test_the_checker_fails_a_wrong_example():
    """The comparison is not vacuous: a different output, or a failing command, fails."""
    assert matches("pose (1.2, ...): ok\n", "pose (1.2, 0.8): ok\n")
    assert not matches("pose (1.2, ...): ok\n", "pose (1.2, 0.8): unreachable\n")
    assert console_steps("$ a \\\n  b\nout\n$ c\n") == [("a \n  b", "out\n"), ("c", "")]
    page = Page([], Path(tempfile.mkdtemp(prefix="gantrytau-doc-check-")))
    block = Block(ROOT / "README.md", 1, "console", "")
    try:
        with pytest.raises(pytest.fail.Exception):
            page._shell("gantrytau ik 1.2 0.8 1.0 0 0 --no-such-flag", block, expected=None)
        with pytest.raises(pytest.fail.Exception):
            page._shell("echo 1", block, expected="2\n")
    finally:
        shutil.rmtree(page.folder, ignore_errors=True)
