"""What a red team gave the package: batches too large to hold, genes that are not real numbers,
masked arrays, seeds out of range, a closed environment. Each is refused with an InputError that
names the argument, before any work."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time

import gymnasium
import numpy as np
import pytest

import neurogen
from neurogen.gym import NeurogenVectorEnv

MAX_SEED = 2**63 - 1  # the CLI's --seed range (settings files are TOML: signed 64-bit)


def virtual(rows: int, genes: int = 18, dtype=np.float32) -> np.ndarray:
    """A (rows, genes) array that holds one row: any size, no memory."""
    return np.broadcast_to(np.zeros(genes, dtype), (rows, genes))


def test_an_oversized_or_misshapen_batch_is_refused_from_its_shape(tmp_path):
    task = neurogen.Task("env2")
    started = time.perf_counter()
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`.*20000000 genes.*in batches"):
        task.evaluate(virtual(10**12))
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`.*2000000 lives.*in batches"):
        neurogen.Task("env2", lives=1000).evaluate(virtual(10_000))
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`.*\(N, 18\).*not shape \(1000000000000, 17\)"):
        task.evaluate(virtual(10**12, 17))
    huge_3d = np.broadcast_to(np.zeros(18), (10**6, 10**6, 18))
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`.*3 dimensions"):
        task.evaluate(huge_3d)
    with pytest.raises(neurogen.InputError, match=r"argument `genome`: expected one genome.*not 1000000000000"):
        task.record(virtual(10**12), tmp_path / "x.rrd")
    assert time.perf_counter() - started < 5, "refused from the shape, not after converting"


def test_initial_genomes_are_bounded_by_the_population_bound():
    wide = neurogen.Task("env2", overrides={"controller": {"hidden_units": 20}})
    assert wide.genome_size == 222
    with pytest.raises(neurogen.InputError, match=r"argument `n`.*20000000 genes"):
        wide.initial_genomes(100_000)  # 22.2 million genes
    assert wide.initial_genomes(3).shape == (3, 222)


REFUSAL_WITHOUT_MEMORY = """
import json, resource, time
import numpy as np
import neurogen

task = neurogen.Task("env2")
row = np.zeros(18, np.float32)
calls = {
    "rows": lambda: task.evaluate(np.broadcast_to(row, (10**7, 18))),
    "genes": lambda: task.evaluate(np.broadcast_to(np.zeros(17, np.float32), (10**7, 17))),
    "list": lambda: task.evaluate([row.tolist()] * 10**7),
    "record": lambda: task.record(np.broadcast_to(row, (10**7, 18)), "x.rrd"),
}
out = {}
for name, call in calls.items():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.perf_counter()
    try:
        call()
        message = None
    except neurogen.InputError as e:
        message = str(e)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    out[name] = {"message": message, "grown_mb": grown_mb, "seconds": time.perf_counter() - started}
print(json.dumps(out))
"""


def test_ten_million_genomes_are_refused_without_allocating(tmp_path):
    # A fresh process: its peak memory is this test's alone.
    done = subprocess.run([sys.executable, "-c", REFUSAL_WITHOUT_MEMORY], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    results = json.loads(done.stdout)
    for name, got in results.items():
        assert got["message"] is not None, f"{name}: not refused"
        assert "argument `genome" in got["message"], (name, got["message"])
        assert got["grown_mb"] < 200, f"{name}: peak memory grew {got['grown_mb']:.0f} MB before the refusal"
        assert got["seconds"] < 2, f"{name}: {got['seconds']:.1f} s before the refusal"
    assert "in batches" in results["rows"]["message"] and "in batches" in results["list"]["message"]


NOT_REAL = {
    "complex128": np.full((2, 18), 0.5 + 1j),
    "<U3": np.full((2, 18), "0.5"),
    "|S3": np.full((2, 18), b"0.5"),
    "object": np.full((2, 18), 0.5, dtype=object),
    "datetime64[s]": np.full((2, 18), np.datetime64(1, "s")),
    "timedelta64[s]": np.full((2, 18), np.timedelta64(1, "s")),
    "bool": np.ones((2, 18), bool),
}


@pytest.mark.parametrize("dtype", sorted(NOT_REAL))
def test_genes_must_be_real_numbers(tmp_path, dtype):
    task = neurogen.Task("env2")
    genomes = NOT_REAL[dtype]
    assert str(genomes.dtype) == dtype
    with pytest.raises(neurogen.InputError, match=rf"argument `genomes`: expected real numbers .*not {re.escape(dtype)}:"):
        task.evaluate(genomes)
    with pytest.raises(neurogen.InputError, match=rf"argument `genome`: expected real numbers .*not {re.escape(dtype)}:"):
        task.record(genomes[0], tmp_path / "x.rrd")


def test_genes_given_as_lists_are_read_as_numpy_reads_them():
    task = neurogen.Task("env2")
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`: expected real numbers .*not <U3"):
        task.evaluate([["0.5"] * 18])
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`: expected real numbers .*not complex128"):
        task.evaluate([[0.5j] * 18])
    # Integers are numbers, and any float width.
    ints = task.evaluate(np.zeros((2, 18), np.int32), seed=3).fitness
    halves = task.evaluate(np.zeros((2, 18), np.float16), seed=3).fitness
    assert ints.tobytes() == halves.tobytes() == task.evaluate(np.zeros((2, 18)), seed=3).fitness.tobytes()


def test_a_masked_array_is_refused_not_read_without_its_mask(tmp_path, avoider):
    task = neurogen.Task("env2")
    masked = np.ma.masked_array(np.vstack([avoider, avoider]), mask=False)
    masked[1, 3] = np.ma.masked
    with pytest.raises(neurogen.InputError, match=r"argument `genomes`.*masked array.*filled"):
        task.evaluate(masked)
    with pytest.raises(neurogen.InputError, match=r"argument `genome`.*masked array"):
        task.record(masked[0], tmp_path / "x.rrd")
    envs = NeurogenVectorEnv(2, "env2")
    envs.reset(seed=1)
    with pytest.raises(neurogen.InputError, match=r"argument `actions`.*masked array"):
        envs.step(np.ma.masked_array(np.zeros(2, np.int64), mask=[True, False]))
    with pytest.raises(neurogen.InputError, match=r"argument `actions`.*masked array"):
        envs.core.step(np.ma.masked_array(np.zeros(2, np.int64), mask=[True, False]))
    one = gymnasium.make("neurogen/Env2-v0")
    one.reset(seed=1)
    with pytest.raises(neurogen.InputError, match=r"argument `actions`.*masked array"):
        one.step(np.ma.masked_array(0, mask=True))


SEED_RANGE = rf"argument `seed`: expected an integer from 0 to {MAX_SEED}"


@pytest.mark.parametrize("seed", [2**64, 2**63, -1, -(2**70), True, 1.5, "1"])
def test_every_seed_is_checked_against_the_clis_range(tmp_path, avoider, seed):
    task = neurogen.Task("env2")
    calls = [
        lambda: task.evaluate(avoider, seed=seed),
        lambda: task.initial_genomes(2, seed=seed),
        lambda: task.record(avoider, tmp_path / "x.rrd", seed),
        lambda: NeurogenVectorEnv(2, "env2").reset(seed=seed),
        lambda: NeurogenVectorEnv(2, "env2").core.reset(seed),
        lambda: gymnasium.make("neurogen/Env2-v0").reset(seed=seed),
    ]
    for call in calls:
        with pytest.raises(neurogen.InputError, match=SEED_RANGE):
            call()
    assert not (tmp_path / "x.rrd").exists()


def test_the_largest_seed_is_taken(avoider):
    task = neurogen.Task("env2")
    assert task.evaluate(avoider, seed=MAX_SEED).fitness.shape == (1,)
    assert task.initial_genomes(1, seed=np.uint64(MAX_SEED)).shape == (1, 18)
    obs, _ = NeurogenVectorEnv(2, "env2").reset(seed=MAX_SEED)
    assert obs.shape == (2, 8)
    obs, _ = gymnasium.make("neurogen/Env2-v0").reset(seed=np.int64(MAX_SEED))
    assert obs.shape == (8,)


def test_a_closed_environment_refuses_to_run():
    envs = NeurogenVectorEnv(3, "env2")
    envs.reset(seed=1)
    envs.step(np.zeros(3, np.int64))
    envs.close()
    envs.close()  # closing twice is harmless, as Gymnasium's own
    with pytest.raises(neurogen.InputError, match="closed"):
        envs.step(np.zeros(3, np.int64))
    with pytest.raises(neurogen.InputError, match="closed"):
        envs.reset(seed=1)
    with pytest.raises(neurogen.InputError, match="closed"):
        envs.core.step(np.zeros(3, np.int64))
    one = gymnasium.make("neurogen/Env2-v0")
    one.reset(seed=1)
    one.close()
    with pytest.raises(neurogen.InputError, match="closed"):
        one.step(0)
    with pytest.raises(neurogen.InputError, match="closed"):
        one.reset(seed=1)


def test_an_unsigned_action_is_refused_as_given_not_as_wrapped():
    envs = NeurogenVectorEnv(2, "env2")
    envs.reset(seed=1)
    with pytest.raises(neurogen.InputError, match=r"argument `actions`: expected actions 0 to 3, not 9223372036854775808$"):
        envs.step(np.array([0, 2**63], np.uint64))
    envs.step(np.array([0, 3], np.uint8))
