"""Type stubs of neurogen's native module (the Rust library through pyo3)."""

from collections.abc import Sequence
from os import PathLike
from typing import Any, Callable, Self, final

import numpy as np
import numpy.typing as npt

__all__ = ["Evaluation", "Generation", "InputError", "KILL_CAUSES", "Run", "Task", "VectorCore", "evolve", "run_program"]

KILL_CAUSES: list[str]

class InputError(ValueError):
    """A setting, file, folder or argument neurogen refuses: the message names where it came
    from and the fix."""

@final
class Evaluation:
    """Genomes evaluated by :meth:`Task.evaluate`, one row per genome."""

    fitness: npt.NDArray[np.float64]
    """(N,) each genome's lives combined as ``evaluation.combine`` says (their mean by default)."""
    descriptors: npt.NDArray[np.float64]
    """(N, 2) the final position (x_mm, y_mm), averaged over the lives: ``Task.descriptor_names``."""
    life_fitness: npt.NDArray[np.float64]
    """(N, L) each life's fitness; L = ``Task.lives`` x environments, environment by environment."""
    steps: npt.NDArray[np.int64]
    """(N, L) steps lived."""
    kill: npt.NDArray[np.int8]
    """(N, L) -1 not killed, else an index into ``KILL_CAUSES``."""
    blocked_moves: npt.NDArray[np.int64]
    """(N, L) blocked moves."""
    recharges: npt.NDArray[np.int64]
    """(N, L) recharges (the modular mode)."""
    start: npt.NDArray[np.float64]
    """(N, L, 3) each life's start pose: x_mm, y_mm, heading_rad."""
    end: npt.NDArray[np.float64]
    """(N, L, 3) each life's final pose."""
    environment: npt.NDArray[np.int64]
    """(L,) each life column's environment, an index into ``Task.environments``."""
    robot_steps: int
    """Robot-steps simulated in all."""

@final
class Task:
    """An experiment's simulator: an environment name or file (``env``), a settings file
    (``settings``) or a run folder (``run``), then ``overrides`` (a dict of settings sections),
    checked as the CLI checks them. ``lives`` per environment (default ``evaluation.lives``);
    ``threads`` 0 or None for one per core."""

    def __new__(
        cls,
        env: str | None = None,
        *,
        settings: str | PathLike[str] | None = None,
        run: str | PathLike[str] | None = None,
        overrides: dict[str, Any] | None = None,
        lives: int | None = None,
        threads: int | None = None,
    ) -> Self: ...
    @property
    def genome_size(self) -> int: ...
    @property
    def lives(self) -> int: ...
    @property
    def environments(self) -> list[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def life_steps(self) -> int: ...
    @property
    def settings_toml(self) -> str: ...
    @property
    def descriptor_names(self) -> list[str]: ...
    @property
    def descriptor_bounds(self) -> npt.NDArray[np.float64]:
        """(2, 2): each descriptor's (lowest, highest), the arena's extent in mm."""
    def initial_genomes(self, n: int, seed: int | None = None) -> npt.NDArray[np.float64]:
        """(n, genome_size) genomes drawn as the settings draw generation 0."""
    def load_genome(self, path: str | PathLike[str]) -> npt.NDArray[np.float64]:
        """The genes of a genome file (a run's best.json), checked against the task's controller."""
    def evaluate(self, genomes: npt.ArrayLike, seed: int | None = None) -> Evaluation:
        """Evaluates each row of ``genomes`` (N, genome_size) in parallel, the GIL released, as
        ``neurogen test --seed SEED`` lives it (bit for bit); ``seed`` 0 to 2^63 - 1, 1 when None.
        Genes are real numbers (a float or int array, not masked); a call takes at most 20 million
        genes and 2 million lives, judged from the shape before anything is read."""
    def record(self, genome: npt.ArrayLike, path: str | PathLike[str], seed: int | None = None) -> str:
        """Records one life of ``genome`` to ``path`` (.rrd) as ``neurogen replay --seed SEED``
        does; returns its summary."""
    def relive(
        self,
        genome: npt.ArrayLike,
        seed: int | None = None,
        pose: tuple[float, float, float] | None = None,
    ) -> dict[str, npt.NDArray[Any]]:
        """One life of ``genome`` (as ``record`` lives it, or from ``pose``: x_mm, y_mm,
        heading_deg) as its controller read and decided each step, a row a step: ``inputs``,
        ``outputs`` (steps, 2), ``wheels`` (steps, 2), and for the Khepera ``sums`` (steps, 2)
        and ``action`` (steps,): what an exported controller computes from the same inputs."""

@final
class Generation:
    """A generation as :func:`evolve`'s callback sees it; ``generation["best"]`` reads an attribute
    as the dict of earlier versions did."""

    generation: int
    """Its number, from 0."""
    best: float
    mean: float
    worst: float
    killed: int
    """How many of its lives were killed."""
    best_genome: npt.NDArray[np.float64]
    """Its best individual's genes."""
    qd_score: float | None
    """MAP-Elites: the archive's QD-score (None under another algorithm)."""
    coverage: float | None
    """MAP-Elites: the share of the archive's cells filled."""
    max_fitness: float | None
    mean_fitness: float | None
    elites: int | None
    def __getitem__(self, key: str, /) -> Any: ...

@final
class Run:
    """What :func:`evolve` returns; ``run["folder"]`` reads an attribute as the dict of earlier
    versions did."""

    folder: str
    """The run folder."""
    completed: bool
    """False when the callback, an error or Ctrl-C stopped it (it can be resumed)."""
    generations: int
    """Generations evaluated."""
    best: list[float]
    mean: list[float]
    summary: str | None
    """The run in one line (None for a run stopped before its final best was chosen)."""
    recording: str | None
    test_fitness: float | None
    """The final best's mean fitness over the final test lives."""
    best_genome: npt.NDArray[np.float64] | None
    qd_score: list[float] | None
    """MAP-Elites: each generation's QD-score (None under another algorithm)."""
    coverage: list[float] | None
    archive: str | None
    """MAP-Elites: the path of ``archive.npz``."""
    def __getitem__(self, key: str, /) -> Any: ...

def evolve(
    env: str | None = None,
    *,
    settings: str | PathLike[str] | None = None,
    overrides: dict[str, Any] | None = None,
    out: str | PathLike[str] | None = None,
    resume: str | PathLike[str] | None = None,
    record: str | PathLike[str] | None = None,
    threads: int | None = None,
    replace: bool = False,
    callback: Callable[[Generation], bool | None] | None = None,
) -> Run:
    """Evolves one run into ``out`` (default ``runs/NAME``) as ``neurogen evolve`` does, or goes on
    with the stopped run in ``resume``; calls ``callback(generation: Generation)`` after each generation
    (return False to stop); returns the run's summary. Under MAP-Elites (``ga.algorithm =
    "map_elites"``) both add the archive's measures (``qd_score``, ``coverage``), and the summary
    the path of ``archive.npz``."""

@final
class VectorCore:
    """The native core of :class:`neurogen.gym.NeurogenVectorEnv`."""

    def __new__(
        cls,
        num_envs: int,
        env: str | None = None,
        *,
        settings: str | PathLike[str] | None = None,
        run: str | PathLike[str] | None = None,
        overrides: dict[str, Any] | None = None,
        actions: str = "discrete",
        threads: int | None = None,
    ) -> Self: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def observation_bounds(self) -> tuple[float, float]: ...
    @property
    def wheels(self) -> bool: ...
    @property
    def life_steps(self) -> int: ...
    def reset(self, seed: int | None = None) -> npt.NDArray[np.float32]:
        """Every robot starts episode 0 of ``seed`` (0 to 2^63 - 1), or its next episode."""
    def close(self) -> None:
        """Frees the robots: a closed core refuses to step or reset."""
    def step(
        self, actions: npt.NDArray[Any]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float64],
        npt.NDArray[np.int8],
    ]: ...

def run_program(argv: Sequence[str]) -> int:
    """Runs the ``neurogen`` program on ``argv`` (the program's name first) and returns its exit
    status, as the ``neurogen`` command does."""
