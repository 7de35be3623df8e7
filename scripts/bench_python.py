"""Speed from Python, beside the Rust figure for the same work.

    python scripts/bench_python.py [--repeats 5] [--seconds 1]

1. Robot-steps per second per core through ``Task.evaluate`` (one thread, whole lives of the
   hand-made avoider in env2) against ``neurogen bench --only steps`` (the same lives in Rust),
   measured pair by pair, in alternating order, so that a drifting machine moves both: the
   median of the pairs' ratios is printed.
2. The vector environment's steps per second for N = 1, 64 and 1024 robots (random actions drawn
   beforehand; every core), the Python loop included.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import time
from pathlib import Path
from statistics import median

import numpy as np

import neurogen

ROOT = Path(__file__).resolve().parents[1]


def rust_env2(binary: Path, seconds: float) -> float:
    """`neurogen bench`'s env2 robot-steps per second per core."""
    out = subprocess.run([str(binary), "bench", "--only", "steps", "--repeats", "1", "--seconds", str(seconds)],
                         capture_output=True, text=True, check=True).stdout
    return float(re.search(r"env2:\s+([\d.]+) M robot-steps/s per core", out).group(1)) * 1e6


def python_env2(task: neurogen.Task, genomes: np.ndarray, seconds: float) -> float:
    """Robot-steps per second through Task.evaluate on one thread, over about `seconds`."""
    steps, started, seed = 0, time.perf_counter(), 0
    while time.perf_counter() - started < seconds:
        steps += task.evaluate(genomes, seed=seed).robot_steps
        seed += 1
    return steps / (time.perf_counter() - started)


def vector_steps(n: int, seconds: float) -> float:
    envs = neurogen.gym.NeurogenVectorEnv(n, "env2")
    envs.reset(seed=1)
    actions = np.random.default_rng(0).integers(0, 4, size=(64, n))
    steps, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        for a in actions:
            envs.step(a)
        steps += len(actions) * n
    return steps / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=1.0)
    parser.add_argument("--neurogen", type=Path, default=ROOT / "target" / "release" / "neurogen")
    args = parser.parse_args()

    avoider = json.loads((ROOT / "assets" / "genomes" / "avoider.json").read_text())["genes"]
    task = neurogen.Task("env2", threads=1)
    genomes = np.repeat(np.array([avoider]), 200, axis=0)
    pairs = []
    for k in range(args.repeats):
        if k % 2 == 0:
            rust, py = rust_env2(args.neurogen, args.seconds), python_env2(task, genomes, args.seconds)
        else:
            py, rust = python_env2(task, genomes, args.seconds), rust_env2(args.neurogen, args.seconds)
        pairs.append((rust, py))
    rust, py = median(p[0] for p in pairs), median(p[1] for p in pairs)
    ratio = median(p[1] / p[0] for p in pairs)
    print(f"env2, one thread, avoider lives: Rust {rust / 1e6:.2f} M robot-steps/s per core; "
          f"Task.evaluate {py / 1e6:.2f} M; Python/Rust {ratio:.3f} (median of {args.repeats} pairs)")
    for n in (1, 64, 1024):
        rate = median(vector_steps(n, args.seconds / 2) for _ in range(3))
        print(f"vector env, N = {n:4}: {rate / 1e6:6.3f} M robot-steps/s ({rate / n:,.0f} steps/s per robot)")


if __name__ == "__main__":
    main()
