"""The CPUs this process may run on: its affinity set where the OS has one (Linux), so that a
container or `taskset` limited to fewer CPUs than the machine has gets as many threads as it can
use; else every CPU."""
from __future__ import annotations

import os


def available_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):  # no affinity on this OS
        return os.cpu_count() or 1
