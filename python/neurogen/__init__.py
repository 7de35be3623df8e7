"""neurogen from Python: the simulated Khepera robot of the paper and its evolution, at native speed.

- :class:`Task` evaluates many genomes at once (in parallel, the GIL released), exactly as
  ``neurogen test`` lives them, and records a life as ``neurogen replay`` does.
- :func:`evolve` runs the settings' algorithm into the run folder ``neurogen evolve`` writes.
- ``gymnasium.make_vec("neurogen/Env2-v0", num_envs=N)`` after ``import neurogen``: a native
  vector environment (:mod:`neurogen.gym`).
- :func:`show` opens a recording in the Rerun viewer, or inline in a Jupyter notebook.

Plugging in an optimiser of your own::

    task = neurogen.Task("env2")
    fitness = task.evaluate(genomes, seed=generation).fitness   # genomes: (N, task.genome_size)
"""

from __future__ import annotations

import os as _os
import shutil as _shutil
import subprocess as _subprocess
from importlib.metadata import version as _version
from pathlib import Path as _Path

from ._neurogen import KILL_CAUSES, Evaluation, Generation, InputError, Run, Task, evolve, run_program

__all__ = ["KILL_CAUSES", "Evaluation", "Generation", "InputError", "Run", "Task", "__version__", "evolve", "run_program", "show"]
__version__ = _version("neurogen")

try:
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # gymnasium is optional (`pip install ./python[gym]`)
    pass
else:
    # `import neurogen` registers "neurogen/Env2-v0" and the others with Gymnasium.
    from . import gym as gym


def _in_notebook() -> bool:
    """True inside a Jupyter kernel (where a viewer window would open far from the user)."""
    try:
        from IPython import get_ipython  # type: ignore[import-not-found]
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and "IPKernelApp" in getattr(shell, "config", {})


def show(path: str | _os.PathLike[str], *, width: int | None = None, height: int | None = None):
    """Opens the recording at ``path`` where you work: in a Jupyter notebook, inline (the Rerun
    SDK's notebook viewer, ``pip install 'rerun-sdk[notebook]==0.36.3'``, ``width`` and ``height``
    in pixels); elsewhere, in the Rerun viewer (``rerun`` on the PATH, as ``pip install
    rerun-sdk==0.36.3`` installs it, or the program ``NEUROGEN_VIEWER`` names), whose process is
    returned.

    Raises :class:`InputError` when the file is missing or there is no viewer to open it in.
    """
    recording = _Path(path)
    if recording.suffix != ".rrd":
        raise InputError(f"argument `path`: expected a recording (a .rrd file), not {str(recording)!r}")
    if not recording.is_file():
        why = "a folder" if recording.is_dir() else "no such file"
        raise InputError(f"argument `path`: expected a recording (a .rrd file), not {str(recording)!r}: {why}")
    if _in_notebook():
        return _show_inline(recording, width, height)
    viewer = _os.environ.get("NEUROGEN_VIEWER") or _shutil.which("rerun")
    if _os.environ.get("NEUROGEN_VIEWER") and not _shutil.which(viewer):
        raise InputError(f"NEUROGEN_VIEWER: expected a viewer program, not {viewer!r}: no such program")
    if viewer is None:
        raise InputError(
            "no Rerun viewer: install one with `pip install rerun-sdk==0.36.3` (it puts `rerun` on the PATH), "
            "or set NEUROGEN_VIEWER to a viewer's path"
        )
    return _subprocess.Popen([viewer, str(recording)])


def _show_inline(recording: _Path, width: int | None, height: int | None) -> None:
    """The recording in the notebook's own viewer: read again into a stream of the SDK's, with its
    layout (the blueprint travels in the file)."""
    try:
        import rerun  # type: ignore[import-not-found]
    except ImportError:
        raise InputError(
            "show() in a notebook needs the Rerun SDK's notebook viewer: pip install 'rerun-sdk[notebook]==0.36.3'"
        ) from None
    stream = rerun.RecordingStream("neurogen")
    stream.log_file_from_path(recording)
    stream.notebook_show(width=width, height=height)
