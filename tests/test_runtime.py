"""vint_adapt.runtime: glibc keeps freed memory for reuse (checked on the process's resident size)."""

from __future__ import annotations

import subprocess
import sys

import pytest

SCRIPT = """
import sys, torch
from vint_adapt.runtime import keep_freed_memory
applied = keep_freed_memory() if sys.argv[1] == "keep" else False
def rss_mb():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 2**20
before = rss_mb()
x = torch.ones(64, 2**20)  # 256 MB, touched
del x
print(applied, round(rss_mb() - before))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc malloc settings are Linux-only")
def test_freed_activation_memory_stays_mapped_for_reuse() -> None:
    def run(mode: str) -> tuple[str, int]:
        out = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, check=True, timeout=120)
        applied, kept_mb = out.stdout.split()
        return applied, int(kept_mb)

    applied, kept = run("keep")
    assert applied == "True" and kept > 200  # the 256 MB stay resident, ready for the next step
    applied, kept = run("default")
    assert applied == "False" and kept < 50  # glibc unmapped them: the next step page-faults them again


def test_keep_freed_memory_is_idempotent() -> None:
    from vint_adapt.runtime import keep_freed_memory

    first = keep_freed_memory()
    assert keep_freed_memory() == first
