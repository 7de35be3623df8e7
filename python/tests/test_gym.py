"""The Gymnasium environments: Gymnasium's own checks, the vector API, next-step autoreset, and
episodes whose return is the life's fitness."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import neurogen
from neurogen.gym import ENVIRONMENTS, NeurogenVectorEnv


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_gymnasiums_own_checks_pass(env_id):
    check_env(gymnasium.make(env_id).unwrapped, skip_render_check=True)
    check_env(gymnasium.make(env_id, actions="wheels").unwrapped, skip_render_check=True)


def test_make_vec_is_native_with_batched_spaces():
    envs = gymnasium.make_vec("neurogen/Env2-v0", num_envs=16)
    assert isinstance(envs, NeurogenVectorEnv) and envs.num_envs == 16
    assert envs.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs, _ = envs.reset(seed=3)
    assert obs.shape == (16, 8) and obs.dtype == np.float32 and envs.observation_space.contains(obs)
    modular = gymnasium.make_vec("neurogen/Env1Modular-v0", num_envs=2, actions="wheels")
    assert modular.single_observation_space.shape == (18,)
    assert modular.single_action_space.shape == (2,)
    obs, _ = modular.reset(seed=1)
    assert (obs[:, -1] == 1.0).all(), "a full battery to start"


def test_episodes_end_autoreset_and_return_their_fitness():
    envs = gymnasium.make_vec("neurogen/Env2-v0", num_envs=32)
    envs.reset(seed=5)
    rng = np.random.default_rng(0)
    returns, ended_before = np.zeros(32), np.zeros(32, bool)
    ends = {"terminated": 0, "truncated": 0}
    for _ in range(1200):
        obs, reward, terminated, truncated, info = envs.step(rng.integers(0, 4, 32))
        # The step after an episode ended starts the next: no reward, not done.
        assert (reward[ended_before] == 0).all() and not (terminated | truncated)[ended_before].any()
        returns[~ended_before] += reward[~ended_before]
        done = terminated | truncated
        if done.any():
            assert np.allclose(returns[done], info["fitness"][done], atol=1e-9)
            assert (info["_fitness"] == done).all() and (info["_kill"] == done).all()
            # A killed episode says why; one that lived its 500 steps says -1.
            assert (info["kill"][terminated] >= 0).all() and (info["kill"][truncated] == -1).all()
            returns[done] = 0
        ends["terminated"] += int(terminated.sum())
        ends["truncated"] += int(truncated.sum())
        ended_before = done
    assert ends["terminated"] > 0 and ends["truncated"] > 0, ends


def test_the_same_seed_gives_the_same_episodes_whatever_the_batch():
    def trace(n, seed):
        envs = NeurogenVectorEnv(n, "env3")
        obs, _ = envs.reset(seed=seed)
        out = [obs[:4]]
        for t in range(300):
            obs, *_ = envs.step(np.full(n, t % 4 if t % 50 < 3 else 0))
            out.append(obs[:4])
        return np.array(out)

    assert trace(4, 7).tobytes() == trace(4, 7).tobytes()
    assert trace(4, 7).tobytes() == trace(200, 7)[:, :4].tobytes(), "robot i's episodes are its own"
    assert trace(4, 7).tobytes() != trace(4, 8).tobytes()


def test_vector_wrappers_and_bad_actions():
    envs = gymnasium.wrappers.vector.RecordEpisodeStatistics(gymnasium.make_vec("neurogen/Env2-v0", num_envs=4))
    envs.reset(seed=1)
    for _ in range(520):
        envs.step(np.zeros(4, np.int64))
    assert len(envs.return_queue) >= 4
    raw = NeurogenVectorEnv(2, "env2")
    raw.reset(seed=1)
    with pytest.raises(neurogen.InputError, match="0 to 3"):
        raw.step(np.array([0, 7]))
    with pytest.raises(ValueError):
        raw.step(np.array([0, 1, 2]))


def test_actions_are_checked_not_coerced():
    envs = NeurogenVectorEnv(4, "env2")
    with pytest.raises(neurogen.InputError, match="reset"):
        envs.step(np.zeros(4, np.int64))
    envs.reset(seed=1)
    for bad in [np.full(4, 2.9), ["1"] * 4, np.zeros((4, 1), np.int64), np.full(4, np.nan), np.array([0, 1, 2, 4])]:
        with pytest.raises(neurogen.InputError, match="argument `actions`"):
            envs.step(bad)
    wheels = NeurogenVectorEnv(3, "env2", actions="wheels")
    wheels.reset(seed=1)
    for bad in [np.full((3, 2), 5.0), np.zeros(6), np.full((3, 2), np.nan)]:
        with pytest.raises(neurogen.InputError, match="argument `actions`"):
            wheels.step(bad)
    with pytest.raises(neurogen.InputError, match="argument `threads`"):
        NeurogenVectorEnv(2, "env2", threads=2000)
    with pytest.raises(neurogen.InputError, match="argument `num_envs`"):
        NeurogenVectorEnv(-1, "env2")


def test_a_registered_modular_env_stays_modular_with_overrides():
    envs = gymnasium.make_vec("neurogen/Env1Modular-v0", num_envs=2, overrides={"ga": {"life_steps": 300}})
    assert envs.reset(seed=0)[0].shape == (2, 18)


@pytest.mark.parametrize("task", ["maze", "maze_target", "maze_final_distance"])
def test_a_maze_episode_in_the_vector_env_is_the_life_evolution_evaluates(task):
    # Policies whose actions are exact in f32 (tanh(±10) is ±1): full ahead, and a spin on the spot.
    genomes = np.zeros((2, 66))
    genomes[0, 64:66] = [10.0, 10.0]
    genomes[1, 64:66] = [10.0, -10.0]
    evaluated = neurogen.Task(task, overrides={"maze": {"episode_steps": 120}}).evaluate(genomes)
    envs = NeurogenVectorEnv(2, task, overrides={"maze": {"episode_steps": 120}}, actions="wheels")
    assert envs.single_observation_space.shape == (5,), "three lasers and two bumpers"
    assert envs.single_action_space.shape == (2,)
    obs, _ = envs.reset(seed=0)
    assert envs.observation_space.contains(obs) and (obs[:, 3:] == -1).all(), "no bumper at the start"
    actions = np.array([[1.0, 1.0], [1.0, -1.0]], np.float32)
    fitness, returns = np.full(2, np.nan), np.zeros(2)
    for _ in range(120):
        obs, reward, terminated, truncated, info = envs.step(actions)
        returns[np.isnan(fitness)] += reward[np.isnan(fitness)]
        for k in np.flatnonzero((terminated | truncated) & np.isnan(fitness)):
            fitness[k] = info["fitness"][k]
    assert (fitness == evaluated.fitness).all(), (fitness, evaluated.fitness)
    assert np.allclose(returns, fitness, atol=1e-4)
    with pytest.raises(neurogen.InputError, match="wheels"):
        NeurogenVectorEnv(1, task)
