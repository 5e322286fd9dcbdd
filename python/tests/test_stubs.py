"""The hand-kept stubs match the compiled module."""

from __future__ import annotations

import subprocess
import sys

import pytest


def test_stubs_match_the_runtime_module() -> None:
    pytest.importorskip("mypy")
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "snakepf_rs._snakepf_rs"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stdout + done.stderr
