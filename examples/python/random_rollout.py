"""A random-action rollout of the vector environment: N robots in env2, stepped natively.

    python examples/python/random_rollout.py [--num-envs 64] [--steps 2000]
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np

import neurogen  # noqa: F401  (registers "neurogen/Env2-v0")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()

    envs = gymnasium.make_vec("neurogen/Env2-v0", num_envs=args.num_envs)
    envs.reset(seed=1)
    fitness, kills = [], 0
    for _ in range(args.steps):
        _, _, terminated, _, info = envs.step(envs.action_space.sample())
        kills += int(terminated.sum())
        if "fitness" in info:
            fitness.extend(info["fitness"][info["_fitness"]])
    print(f"{len(fitness)} episodes: mean fitness {np.mean(fitness):.3f}, {kills} killed")


if __name__ == "__main__":
    main()
