"""CMA-ES (the `cma` package) evolving the paper's perceptron in env2 through neurogen.Task.

    python examples/python/cma_es.py [--evaluations 4000] [--out recordings/cma-es.rrd]

Each generation's genomes are evaluated at once, in parallel (3 lives each, the same start poses
for every genome of a generation), and the best is recorded for the Rerun viewer at the end.
"""

from __future__ import annotations

import argparse

import cma
import numpy as np

import neurogen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("--evaluations", type=int, default=4000, help="genomes to evaluate in all")
    parser.add_argument("--out", default="recordings/cma-es.rrd", help="the best genome's recording")
    args = parser.parse_args()

    task = neurogen.Task("env2", lives=3)
    es = cma.CMAEvolutionStrategy(np.zeros(task.genome_size), 0.5, {"seed": 1, "verbose": -9})
    generation = 0
    while es.countevals < args.evaluations and not es.stop():
        genomes = np.array(es.ask())
        fitness = task.evaluate(genomes, seed=generation).fitness
        es.tell(list(genomes), list(-fitness))  # cma minimises
        print(f"generation {generation}: best {fitness.max():.3f}, mean {fitness.mean():.3f}")
        generation += 1
    best = es.result.xfavorite  # the distribution's mean: less lucky than the best sample
    test = task.evaluate(best, seed=10_000).fitness[0]
    print(f"best genome: fitness {test:.3f} over {task.lives} fresh lives")
    print(task.record(best, args.out))


if __name__ == "__main__":
    main()
