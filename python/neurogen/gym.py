"""neurogen's Gymnasium environments: a native vector environment (N robots stepped together in
Rust, the GIL released) and a single environment on top of it.

After ``import neurogen``: ``gymnasium.make_vec("neurogen/Env2-v0", num_envs=64)`` or
``gymnasium.make("neurogen/Env2-v0")``; every task has one (``neurogen/Maze-v0``,
``neurogen/MazeTarget-v0``, ``neurogen/MazeFinalDistance-v0``: Kheperax's tasks, below).

- Observations: the 8 IR readings in 0..1 (S0..S7; a sensor that `sensors.used` leaves out reads
  0); in the modular mode also the 8 light
  readings, the floor sensor (1 over the charging area) and the battery's level (a fraction of a
  full one).
- Actions: the paper's four (``Discrete(4)``: 0 forward, 1 backward, 2 turn left, 3 turn right),
  or with ``actions="wheels"`` the two wheel speeds as fractions of v_max (``Box(-1, 1, (2,))``).
- Reward: the step's fitness increment ``V * sqrt(1 - dv) * (1 - i)`` over the maximum life, so
  an episode's return is its fitness.
- A kill (spinning, stuck, oscillating, battery empty) terminates an episode; the maximum life
  (``ga.life_steps``, 500) truncates it. Autoreset: next step (Gymnasium's default). On an
  episode's last step ``info["fitness"]`` is its fitness and ``info["kill"]`` why it was killed
  (an index into ``neurogen.KILL_CAUSES``, -1 when it lived it out), masked by ``"_fitness"`` and
  ``"_kill"``.
- In the modular mode the light follower drives while the robot homes, as in the paper.

The maze tasks (Kheperax's robot in its standard maze, docs/model.md): observations the three
lasers (metres to a wall, -1 when none is in range) and the two bumpers (±1); actions the two
wheel speeds (``Box(-1, 1, (2,))``, the only kind); reward Kheperax's (minus the squared wheel
moves; minus the distance to the target; -1 a step to the target), so an episode's return is its
fitness. Reaching the target terminates; ``maze.episode_steps`` (1000) truncates. Every episode
starts at the maze's start, as evolution's does.
"""

from __future__ import annotations

import operator
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from ._neurogen import InputError, VectorCore

#: The registered environments: id -> keyword arguments of the environment.
ENVIRONMENTS: dict[str, dict[str, Any]] = {
    "neurogen/Env1-v0": {"env": "env1"},
    "neurogen/Env2-v0": {"env": "env2"},
    "neurogen/Env3-v0": {"env": "env3"},
    "neurogen/Env4-v0": {"env": "env4"},
    "neurogen/Env1Modular-v0": {"env": "env1", "mode": "modular"},
    "neurogen/Maze-v0": {"env": "maze", "actions": "wheels"},
    "neurogen/MazeTarget-v0": {"env": "maze_target", "actions": "wheels"},
    "neurogen/MazeFinalDistance-v0": {"env": "maze_final_distance", "actions": "wheels"},
}


class NeurogenVectorEnv(VectorEnv):
    """``num_envs`` robots in one environment, stepped natively."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        env: str | None = "env2",
        *,
        settings: str | None = None,
        run: str | None = None,
        overrides: dict[str, Any] | None = None,
        mode: str | None = None,
        actions: str = "discrete",
        threads: int = 0,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise InputError(f"argument `render_mode`: neurogen environments render as recordings (Task.record), not {render_mode!r}")
        if mode is not None:
            overrides = {**(overrides or {}), "mode": mode}
        self.core = VectorCore(num_envs, env, settings=settings, run=run, overrides=overrides, actions=actions, threads=threads)
        self.num_envs = self.core.num_envs
        self.render_mode = None
        size = self.core.observation_size
        low, high = self.core.observation_bounds
        self.single_observation_space = spaces.Box(low, high, (size,), np.float32)
        if self.core.wheels:
            self.single_action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        else:
            self.single_action_space = spaces.Discrete(4)
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._seeded = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Every robot starts a new episode: episode 0 of ``seed`` (0 to 2^63 - 1, the CLI's
        ``--seed``), or each robot's next one."""
        drawn = seed
        if seed is None and not self._seeded:
            # Unseeded, as Gymnasium's own environments are: a fresh seed from the OS.
            drawn = int(np.random.SeedSequence().entropy) % (1 << 63)
        # The core checks `seed` (and refuses a closed environment) before Gymnasium sees it.
        observations = self.core.reset(drawn)
        super().reset(seed=None if seed is None else operator.index(seed))
        self._seeded = True
        return observations, {}

    def step(self, actions):
        if not self._seeded and not self.closed:
            raise InputError("the environment has not been reset: call reset() before step()")
        observations, rewards, terminated, truncated, fitness, kill = self.core.step(self._checked(actions))
        ended = ~np.isnan(fitness)
        infos: dict[str, Any] = {}
        if ended.any():
            # On an episode's last step: its fitness, and why it was killed (-1: it lived it out).
            infos = {"fitness": np.where(ended, fitness, 0.0), "_fitness": ended, "kill": kill, "_kill": ended}
        return observations, rewards, terminated, truncated, infos

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the robots: a closed environment refuses to step or reset."""
        self.core.close()

    def _checked(self, actions) -> np.ndarray:
        """``actions`` as the core takes them, or the refusal saying what they must be."""
        n = self.num_envs
        if isinstance(actions, np.ma.MaskedArray):
            raise InputError(
                "argument `actions`: expected a plain array, not a masked array (numpy.ma), whose mask would "
                "be ignored: pass `actions.filled(value)`"
            )
        given = actions if isinstance(actions, np.ndarray) else self._array(actions)
        if self.core.wheels:
            if given.shape != (n, 2) or given.dtype.kind not in "fiu":
                raise InputError(f"argument `actions`: expected ({n}, 2) wheel speeds, not {given.dtype} of shape {given.shape}")
            return given.astype(np.float32, copy=False)  # the core checks the range
        if given.shape != (n,) or given.dtype.kind not in "iu":
            raise InputError(
                f"argument `actions`: expected {n} integer actions (0 forward, 1 backward, 2 turn left, "
                f"3 turn right), not {given.dtype} of shape {given.shape}"
            )
        if given.dtype.kind == "u" and given.size and given.max() > 3:
            # Cast to int64, the largest unsigned actions would wrap to negative numbers.
            raise InputError(f"argument `actions`: expected actions 0 to 3, not {given.max()}")
        return given.astype(np.int64, copy=False)  # the core checks 0 to 3

    @staticmethod
    def _array(actions) -> np.ndarray:
        try:
            return np.asarray(actions)
        except (TypeError, ValueError) as e:
            raise InputError(f"argument `actions`: expected an array, not {actions!r} ({e})") from None


class NeurogenEnv(gymnasium.Env):
    """One robot: the vector environment with one, for Gymnasium's single-environment API."""

    metadata = {"render_modes": []}

    def __init__(self, env: str | None = "env2", render_mode: str | None = None, **kwargs: Any) -> None:
        self._vector = NeurogenVectorEnv(1, env, render_mode=render_mode, **kwargs)
        self.observation_space = self._vector.single_observation_space
        self.action_space = self._vector.single_action_space
        self.render_mode = None
        self._ended = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        observations, _ = self._vector.reset(seed=seed)  # checks `seed` first
        super().reset(seed=None if seed is None else operator.index(seed))
        self._ended = False
        return observations[0], {}

    def close(self) -> None:
        self._vector.close()

    def step(self, action):
        if self._ended:
            raise InputError("the episode has ended: call reset() first")
        action = np.asanyarray(action)[None, ...]  # a masked array stays one, to be refused
        observations, rewards, terminated, truncated, infos = self._vector.step(action)
        self._ended = bool(terminated[0] or truncated[0])
        info = {"fitness": float(infos["fitness"][0]), "kill": int(infos["kill"][0])} if self._ended else {}
        return observations[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info


def register_envs() -> None:
    """Registers :data:`ENVIRONMENTS` with Gymnasium (``import neurogen`` does)."""
    for env_id, kwargs in ENVIRONMENTS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="neurogen.gym:NeurogenEnv",
            vector_entry_point="neurogen.gym:NeurogenVectorEnv",
            kwargs=kwargs,
        )


register_envs()
