"""MAP-Elites with pyribs over the final position in env2: which places of the arena can a
perceptron end its life in, and how well does it avoid obstacles getting there?

    python examples/python/map_elites.py [--iterations 200] [--out recordings/map-elites.png]

The archive is a 20 x 20 grid over the arena; its heatmap is saved as a PNG.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from ribs.archives import GridArchive  # noqa: E402
from ribs.emitters import GaussianEmitter  # noqa: E402
from ribs.schedulers import Scheduler  # noqa: E402
from ribs.visualize import grid_archive_heatmap  # noqa: E402

import neurogen  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0].replace("\n", " "))
    parser.add_argument("--iterations", type=int, default=200)
    parser.add_argument("--batch", type=int, default=64, help="genomes per iteration")
    parser.add_argument("--out", default="recordings/map-elites.png", help="the archive's heatmap")
    args = parser.parse_args()

    Path(args.out).parent.mkdir(parents=True, exist_ok=True)  # before the work, not after
    task = neurogen.Task("env2")
    bounds = [tuple(b) for b in task.descriptor_bounds]
    archive = GridArchive(solution_dim=task.genome_size, dims=[20, 20], ranges=bounds, seed=1)
    start = task.initial_genomes(1, seed=1)[0]
    emitters = [GaussianEmitter(archive, sigma=0.3, x0=start, batch_size=args.batch, seed=1)]
    scheduler = Scheduler(archive, emitters)
    for iteration in range(args.iterations):
        genomes = scheduler.ask()
        evaluated = task.evaluate(genomes, seed=1)
        scheduler.tell(evaluated.fitness, evaluated.descriptors)
        if iteration % 20 == 0 or iteration == args.iterations - 1:
            s = archive.stats
            print(f"iteration {iteration}: coverage {s.coverage:.3f}, QD-score {s.qd_score:.2f}, best {s.obj_max:.3f}")

    fig, ax = plt.subplots(figsize=(6, 5))
    grid_archive_heatmap(archive, ax=ax, cmap="viridis", vmin=0, vmax=1)
    ax.set_title("MAP-Elites archive in env2: fitness of the elite per final position")
    ax.set_xlabel("final x (mm)")
    ax.set_ylabel("final y (mm)")
    fig.axes[-1].set_ylabel("fitness of the elite")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"archive: {len(archive)} of {archive.cells} cells; heatmap {args.out}")


if __name__ == "__main__":
    main()
