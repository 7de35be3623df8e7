"""The examples under examples/python run, with small budgets, and leave what they say."""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import ROOT


def example(name: str, *args: str, cwd) -> str:
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / name), *args],
                          cwd=cwd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_cma_es_improves_and_records_its_best(tmp_path):
    out = example("cma_es.py", "--evaluations", "600", "--out", str(tmp_path / "best.rrd"), cwd=tmp_path)
    best = [float(x) for x in re.findall(r"best (\d\.\d+)", out)]
    assert max(best[-3:]) > best[0], out
    assert (tmp_path / "best.rrd").read_bytes()[:4] == b"RRF2"


def test_map_elites_fills_an_archive_and_plots_it(tmp_path):
    out = example("map_elites.py", "--iterations", "15", "--batch", "32", "--out", str(tmp_path / "a.png"), cwd=tmp_path)
    cells = int(re.search(r"archive: (\d+) of 400 cells", out).group(1))
    assert cells > 10, out
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_random_rollout_ends_episodes(tmp_path):
    out = example("random_rollout.py", "--num-envs", "8", "--steps", "600", cwd=tmp_path)
    episodes = int(re.search(r"(\d+) episodes", out).group(1))
    assert episodes >= 8, out
