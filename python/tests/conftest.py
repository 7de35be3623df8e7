"""What the Python tests share: the repository, the `neurogen` program built from it, and a
few genomes."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def neurogen_bin() -> Path:
    """The program the README's test command built (`NEUROGEN_BIN` to test another)."""
    path = Path(os.environ.get("NEUROGEN_BIN", ROOT / "target" / "release" / "neurogen"))
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "--locked"], cwd=ROOT, check=True)
    return path


def run(binary: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Runs the program; fails the test with its stderr when it fails."""
    done = subprocess.run([str(binary), *args], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, f"neurogen {' '.join(args)} exited {done.returncode}:\n{done.stderr}"
    return done


@pytest.fixture(scope="session")
def avoider() -> np.ndarray:
    """The hand-made genome of assets/genomes/avoider.json."""
    return np.array(json.loads((ROOT / "assets" / "genomes" / "avoider.json").read_text())["genes"])


def random_genomes(n: int, size: int, seed: int) -> np.ndarray:
    """Genomes in -1..1 rounded to float32, as a genome file keeps them."""
    return np.random.default_rng(seed).uniform(-1, 1, (n, size)).astype(np.float32).astype(np.float64)


def write_genome(path: Path, genes: np.ndarray) -> Path:
    path.write_text(json.dumps({"genes": [float(np.float32(g)) for g in genes]}))
    return path
