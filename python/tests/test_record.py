"""Recordings from Python: Task.record writes what `neurogen replay` writes; show opens it."""

from __future__ import annotations

import os
import sys

import pytest

import neurogen
from conftest import run, write_genome

RRD_MAGIC = b"RRF2"


def test_record_is_the_replay_of_the_cli(tmp_path, neurogen_bin, avoider):
    task = neurogen.Task("env3")
    path = tmp_path / "life.rrd"
    summary = task.record(avoider, path, seed=3)
    assert path.read_bytes()[:4] == RRD_MAGIC and path.stat().st_size > 50_000
    genome = write_genome(tmp_path / "avoider.json", avoider)
    done = run(neurogen_bin, "replay", "--genome", str(genome), "--env", "env3", "--seed", "3",
               "--save", str(tmp_path / "cli.rrd"), cwd=tmp_path)
    # The same life: everything after the title ("...: from (x, y) mm, ... fitness ...").
    cli = next(line for line in done.stderr.splitlines() if "fitness" in line)
    assert summary.split(": from ", 1)[1] == cli.split(": from ", 1)[1]
    with pytest.raises(neurogen.InputError, match="rrd"):
        task.record(avoider, tmp_path / "life.txt")


def test_threads_recording_to_one_path_each_write_a_whole_file(tmp_path, avoider):
    # Each call writes a temporary file of its own (NAME.rrd.PID.N.part): the last to finish
    # leaves a whole recording under the name, and no part is left over.
    import threading
    task = neurogen.Task("env2")
    path = tmp_path / "same.rrd"
    errors = []

    def record(seed):
        try:
            task.record(avoider, path, seed=seed)
        except Exception as e:  # noqa: BLE001 - every failure is the test's
            errors.append(e)

    threads = [threading.Thread(target=record, args=(seed,)) for seed in range(1, 5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert errors == []
    data = path.read_bytes()
    # Rerun's stream footer ends the file: its span, checksum, then RRF2 FOOT and one entry.
    assert data[:4] == RRD_MAGIC and data[-12:-4] == b"RRF2FOOT"
    start, length = int.from_bytes(data[-32:-24], "little"), int.from_bytes(data[-24:-16], "little")
    assert start + length == len(data) - 32
    assert [p.name for p in tmp_path.iterdir()] == ["same.rrd"]


def test_show_opens_the_viewer_on_the_file(tmp_path, avoider):
    path = tmp_path / "life.rrd"
    neurogen.Task("env2").record(avoider, path)
    seen = tmp_path / "seen"
    viewer = tmp_path / "viewer"
    viewer.write_text(f"#!{sys.executable}\nimport sys, pathlib\npathlib.Path({str(seen)!r}).write_text(sys.argv[1])\n")
    viewer.chmod(0o755)
    os.environ["NEUROGEN_VIEWER"] = str(viewer)
    try:
        assert neurogen.show(path).wait(timeout=30) == 0
    finally:
        del os.environ["NEUROGEN_VIEWER"]
    assert seen.read_text() == str(path)
    with pytest.raises(neurogen.InputError, match="no such file"):
        neurogen.show(tmp_path / "missing.rrd")
    os.environ["NEUROGEN_VIEWER"] = str(tmp_path / "no-viewer")
    try:
        with pytest.raises(neurogen.InputError, match="NEUROGEN_VIEWER"):
            neurogen.show(path)
    finally:
        del os.environ["NEUROGEN_VIEWER"]


def test_show_in_a_notebook_is_inline(tmp_path, avoider, monkeypatch):
    path = tmp_path / "life.rrd"
    neurogen.Task("env2").record(avoider, path)
    calls = []

    class Stream:
        def __init__(self, application_id):
            calls.append(("stream", application_id))

        def log_file_from_path(self, file):
            calls.append(("log", str(file)))

        def notebook_show(self, width=None, height=None):
            calls.append(("show", width, height))

    monkeypatch.setattr(neurogen, "_in_notebook", lambda: True)
    monkeypatch.setitem(sys.modules, "rerun", type(sys)("rerun"))
    sys.modules["rerun"].RecordingStream = Stream
    assert neurogen.show(path, width=900) is None
    assert calls == [("stream", "neurogen"), ("log", str(path)), ("show", 900, None)]
    monkeypatch.setitem(sys.modules, "rerun", None)  # not installed
    with pytest.raises(neurogen.InputError, match="notebook"):
        neurogen.show(path)
