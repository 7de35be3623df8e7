"""neurogen from Python: the simulated Khepera robot of the paper and its evolution, at native speed.

- :class:`Task` evaluates many genomes at once (in parallel, the GIL released), exactly as
  ``neurogen test`` lives them, and records a life as ``neurogen replay`` does.
- :func:`evolve` runs the settings' algorithm into the run folder ``neurogen evolve`` writes.
- ``gymnasium.make_vec("neurogen/Env2-v0", num_envs=N)`` after ``import neurogen``: a native
  vector environment (:mod:`neurogen.gym`).
- :func:`show` opens a recording in the Rerun viewer.

Plugging in an optimiser of your own::

    task = neurogen.Task("env2")
    fitness = task.evaluate(genomes, seed=generation).fitness   # genomes: (N, task.genome_size)
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from ._neurogen import KILL_CAUSES, Evaluation, InputError, Task, evolve

__all__ = ["KILL_CAUSES", "Evaluation", "InputError", "Task", "evolve", "show"]

try:
    import gymnasium  # noqa: F401
except ImportError:  # gymnasium is optional (`pip install ./python[gym]`)
    pass
else:
    # `import neurogen` registers "neurogen/Env2-v0" and the others with Gymnasium.
    from . import gym as gym


def show(path: str | os.PathLike[str]) -> subprocess.Popen[bytes]:
    """Opens the recording at ``path`` in the Rerun viewer (``rerun`` on the PATH, as
    ``pip install rerun-sdk==0.36.3`` installs it) and returns the viewer's process.

    Raises :class:`InputError` when the file is missing or no viewer is installed.
    """
    recording = Path(path)
    if recording.suffix != ".rrd":
        raise InputError(f"argument `path`: expected a recording (a .rrd file), not {str(recording)!r}")
    if not recording.is_file():
        why = "a folder" if recording.is_dir() else "no such file"
        raise InputError(f"argument `path`: expected a recording (a .rrd file), not {str(recording)!r}: {why}")
    viewer = os.environ.get("NEUROGEN_VIEWER") or shutil.which("rerun")
    if os.environ.get("NEUROGEN_VIEWER") and not shutil.which(viewer):
        raise InputError(f"NEUROGEN_VIEWER: expected a viewer program, not {viewer!r}: no such program")
    if viewer is None:
        raise InputError(
            "no Rerun viewer: install one with `pip install rerun-sdk==0.36.3` (it puts `rerun` on the PATH), "
            "or set NEUROGEN_VIEWER to a viewer's path"
        )
    return subprocess.Popen([viewer, str(recording)])
