"""What a red team gave the package: seeds out of range. Each is refused with an InputError that
names the argument, before any work."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import neurogen
from neurogen.gym import NeurogenVectorEnv

MAX_SEED = 2**63 - 1  # the CLI's --seed range (settings files are TOML: signed 64-bit)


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
