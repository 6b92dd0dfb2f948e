"""The threaded batch functions (runtime/c/gantrytau_batch.c) under ThreadSanitizer.

tests/c/batch_threads_driver.c runs gt_ik_batch, gt_ik_all_batch, gt_jacobians_batch and
gt_constraints_batch on 500 poses (workspace, unreachable, NaN, inf and out-of-range rows) with
2, 3 and 8 threads several times, and all six batch functions from four of the caller's threads
at once; every output must equal the 1-thread result byte for byte, and TSan must report nothing.
A deliberately racy probe checks first that TSan reports races here at all. The driver is also
built strictly (C99, -Wpedantic, warnings as errors) and run without a sanitizer.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
GENERATED_C = ROOT / "generated" / "c"
RUNTIME = ROOT / "runtime" / "c"
SOURCES = [RUNTIME / "gantrytau.c", RUNTIME / "gantrytau_path.c", RUNTIME / "gantrytau_batch.c"]
DRIVER = ROOT / "tests" / "c" / "batch_threads_driver.c"
# the mechanism alone (-DGT_HAS_LIMITS=0): the driver's mode 011 is past the default limits' cones
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wshadow", "-O2", "-DGT_HAS_LIMITS=0"]
TSAN = ["-std=c99", "-g", "-O1", "-fsanitize=thread", "-fno-omit-frame-pointer", "-DGT_HAS_LIMITS=0"]
# every report, not only the first; a report makes the exit code 66
TSAN_ENV = dict(os.environ, TSAN_OPTIONS="halt_on_error=0 exitcode=66")
FUNCTIONS = ("ik", "ik_all", "jacobians", "constraints", "ik_track", "fk_track")

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")

_PROBE = r"""
#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <stdio.h>
static int shared;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static void *work(void *argument)
{
    (void)argument;
    if (LOCKED) pthread_mutex_lock(&lock);
    ++shared;
    if (LOCKED) pthread_mutex_unlock(&lock);
    return NULL;
}
int main(void)
{
    pthread_t thread;
    if (pthread_create(&thread, NULL, work, NULL) != 0) return 3;
    work(NULL);
    pthread_join(thread, NULL);
    printf("%d\n", shared);
    return 0;
}
"""


def _build_probe(folder: Path, locked: bool) -> subprocess.CompletedProcess:
    name = "clean" if locked else "racy"
    source = folder / f"{name}.c"
    source.write_text(_PROBE.replace("LOCKED", "1" if locked else "0"))
    build = subprocess.run(["gcc", *TSAN, str(source), "-pthread", "-o", str(folder / name)], capture_output=True,
                           text=True)
    if build.returncode != 0:
        return build
    return subprocess.run([str(folder / name)], capture_output=True, text=True, env=TSAN_ENV, timeout=60)


@pytest.fixture(scope="module")
def tsan(tmp_path_factory):
    """A folder to build in, or a skip: gcc must build TSan binaries here, and they must run (on
    some kernels they stop at once with "FATAL: ThreadSanitizer: unexpected memory mapping")."""
    folder = tmp_path_factory.mktemp("tsan")
    probe = _build_probe(folder, locked=True)
    if not (folder / "clean").exists():
        pytest.skip(f"gcc cannot build with -fsanitize=thread (is libtsan installed?): {probe.stderr[-600:]}")
    if probe.returncode != 0 or "ThreadSanitizer" in probe.stderr:
        pytest.skip(f"ThreadSanitizer binaries do not run here (exit {probe.returncode}): {probe.stderr[-600:]}")
    return folder


def test_tsan_reports_a_race_here(tsan):
    """The control: without it a run with no report could mean TSan sees nothing."""
    racy = _build_probe(tsan, locked=False)
    assert racy.returncode == 66 and "WARNING: ThreadSanitizer: data race" in racy.stderr, racy.stderr[-2000:]


def _check_run(result: subprocess.CompletedProcess, n: int) -> None:
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-6000:]
    assert "WARNING: ThreadSanitizer" not in result.stderr, result.stderr[-6000:]
    summary = re.search(r"^batch_threads_driver: (\d+) poses, .*: (\d+) comparisons, (\d+) failures; rows ok: (.*)$",
                        result.stdout, re.M)
    assert summary, result.stdout[-3000:]
    assert int(summary.group(1)) == n and int(summary.group(2)) > 0 and int(summary.group(3)) == 0
    rows_ok = dict((name, int(value)) for name, value in re.findall(r"(\w+) (\d+)", summary.group(4)))
    assert set(rows_ok) == set(FUNCTIONS), rows_ok
    # some rows solved and some refused or unreachable, in every batch
    assert all(0 < ok < n for ok in rows_ok.values()), rows_ok


def test_batches_race_free_and_equal_on_any_thread_count(tsan):
    binary = tsan / "batch_threads_driver"
    subprocess.run(["gcc", *TSAN, "-I", str(GENERATED_C), str(DRIVER), *map(str, SOURCES), "-lm", "-pthread", "-o",
                    str(binary)], check=True)
    result = subprocess.run([str(binary), "500", "4"], capture_output=True, text=True, env=TSAN_ENV, timeout=600)
    _check_run(result, 500)


def test_driver_compiles_strictly_and_runs_without_sanitizer(tmp_path):
    binary = tmp_path / "batch_threads_driver"
    subprocess.run(["gcc", *STRICT, "-I", str(GENERATED_C), str(DRIVER), *map(str, SOURCES), "-lm", "-pthread", "-o",
                    str(binary)], check=True)
    result = subprocess.run([str(binary), "500", "4"], capture_output=True, text=True, timeout=300)
    _check_run(result, 500)
