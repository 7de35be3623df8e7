"""The type stubs say what the native module is: mypy's stubtest compares them with it."""

from __future__ import annotations

import subprocess
import sys


def test_the_stubs_match_the_native_module(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mypy.stubtest", "neurogen._neurogen"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
