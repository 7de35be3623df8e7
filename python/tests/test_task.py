"""neurogen.Task: the batch evaluator is the CLI's model, bit for bit, in parallel, GIL released."""

from __future__ import annotations

import csv
import threading
import time

import numpy as np
import pytest

import neurogen
from conftest import random_genomes, run, write_genome


def lives_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("settings_text, flags", [
    ("", []),
    ('[evaluation]\nlives = 3\nenvironments = ["env3"]\n', ["--as-evaluated"]),
    ('mode = "modular"\nenvironment = "env1"\n[sensors]\nnoise = "gaussian"\n', []),
])
def test_evaluate_is_neurogen_test_bit_for_bit(tmp_path, neurogen_bin, avoider, settings_text, flags):
    settings = tmp_path / "settings.toml"
    settings.write_text(settings_text)
    genomes = np.vstack([avoider, random_genomes(3, 18, seed=5)])
    task = neurogen.Task(settings=settings, lives=4)
    got = task.evaluate(genomes, seed=7)
    lives = len(task.environments) * 4
    assert got.life_fitness.shape == (4, lives)
    for k, genes in enumerate(genomes):
        genome = write_genome(tmp_path / f"g{k}.json", genes)
        out = tmp_path / f"test{k}"
        run(neurogen_bin, "test", "--genome", str(genome), "--config", str(settings), "--lives", "4",
            "--seed", "7", "--out", str(out), *flags, cwd=tmp_path)
        rows = lives_csv(out / "lives.csv")
        assert len(rows) == lives
        for j, row in enumerate(rows):
            assert float(row["fitness"]) == got.life_fitness[k, j], f"genome {k} life {j}"
            assert int(row["steps"]) == got.steps[k, j]
            assert int(row["blocked_moves"]) == got.blocked_moves[k, j]
            assert int(row["recharges"]) == got.recharges[k, j]
            cause = neurogen.KILL_CAUSES[got.kill[k, j]] if got.kill[k, j] >= 0 else ""
            assert row["kill"] == cause
            assert np.float32(float(row["start_x_mm"])) == np.float32(got.start[k, j, 0])
            assert task.environments[got.environment[j]] == row["environment"]
    # The fitness is the lives' mean (evaluation.combine's default).
    assert np.allclose(got.fitness, got.life_fitness.mean(axis=1), rtol=0, atol=1e-12)


def test_results_do_not_depend_on_threads(avoider):
    genomes = np.vstack([avoider, random_genomes(40, 18, seed=6)])
    one = neurogen.Task("env3", lives=3, threads=1).evaluate(genomes, seed=2)
    two = neurogen.Task("env3", lives=3, threads=2).evaluate(genomes, seed=2)
    assert one.life_fitness.tobytes() == two.life_fitness.tobytes()
    assert one.descriptors.tobytes() == two.descriptors.tobytes()


def test_descriptors_are_the_final_position_within_the_arena(avoider):
    task = neurogen.Task("env2", lives=2)
    got = task.evaluate(np.vstack([avoider, random_genomes(20, 18, seed=8)]), seed=3)
    assert task.descriptor_names == ["final_x_mm", "final_y_mm"]
    assert np.array_equal(got.descriptors, got.end[:, :, :2].mean(axis=1))
    low, high = task.descriptor_bounds[:, 0], task.descriptor_bounds[:, 1]
    assert ((got.descriptors >= low) & (got.descriptors <= high)).all()
    # The avoider roams: it does not end where it started.
    assert np.hypot(*(got.end[0, 0, :2] - got.start[0, 0, :2])) > 50


def test_evaluate_releases_the_gil(avoider):
    task = neurogen.Task("env2", threads=1)
    genomes = np.repeat(avoider[None, :], 4000, axis=0)
    span = {}

    def evaluate():
        span["start"] = time.perf_counter()
        task.evaluate(genomes, seed=1)
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=evaluate)
    beats = []
    worker.start()
    while worker.is_alive():
        beats.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    middle = (span["start"] + 0.25 * (span["end"] - span["start"]), span["end"] - 0.25 * (span["end"] - span["start"]))
    assert span["end"] - span["start"] > 0.05, "a long enough evaluation to tell"
    assert any(middle[0] < b < middle[1] for b in beats), "Python ran while the simulator did"


def test_initial_genomes_are_generation_0(tmp_path, neurogen_bin):
    task = neurogen.Task("env2")
    genomes = task.initial_genomes(5, seed=4)
    assert genomes.shape == (5, 18)
    assert np.abs(genomes).max() <= 1.0 and len(np.unique(genomes.round(6), axis=0)) == 5


def test_inputs_are_refused_with_where_and_why(tmp_path):
    with pytest.raises(neurogen.InputError, match="env9"):
        neurogen.Task("env9")
    with pytest.raises(neurogen.InputError, match=r"(?s)overrides.*ga\.population"):
        neurogen.Task("env2", overrides={"ga": {"population": -3}})
    with pytest.raises(neurogen.InputError, match="overrides"):
        neurogen.Task("env2", overrides={"ga": {"population": object()}})
    with pytest.raises(neurogen.InputError, match=r"\(N, 18\)"):
        neurogen.Task("env2").evaluate(np.zeros((2, 5)))
    with pytest.raises(neurogen.InputError, match="finite"):
        neurogen.Task("env2").evaluate(np.full((1, 18), np.nan))
    with pytest.raises(neurogen.InputError, match="lives"):
        neurogen.Task("env2", lives=0)
    with pytest.raises(neurogen.InputError, match="in batches"):
        neurogen.Task("env2", lives=100_000).evaluate(np.zeros((101, 18)))
    missing = tmp_path / "nothing.toml"
    with pytest.raises(neurogen.InputError, match="nothing.toml"):
        neurogen.Task(settings=missing)
    with pytest.raises(neurogen.InputError, match="not both"):
        neurogen.Task(settings=missing, run=tmp_path)


def test_odd_arguments_are_refused_not_crashed_on(tmp_path):
    cycle: dict = {}
    cycle["ga"] = cycle
    with pytest.raises(neurogen.InputError, match="nested"):
        neurogen.Task("env2", overrides=cycle)
    deep: object = 1
    for _ in range(10_000):
        deep = [deep]
    with pytest.raises(neurogen.InputError, match="nested"):
        neurogen.Task("env2", overrides={"ga": {"x": deep}})
    task = neurogen.Task("env2")
    for call, name in [
        (lambda: task.initial_genomes(2**62), "n"),
        (lambda: task.evaluate(np.zeros((1, 18)), seed=-1), "seed"),
        (lambda: task.evaluate(np.zeros((1, 18)), seed=2**70), "seed"),
        (lambda: neurogen.Task("env2", lives=-1), "lives"),
        (lambda: neurogen.Task("env2", threads=5000), "threads"),
        (lambda: task.evaluate("abc"), "genomes"),
        (lambda: task.evaluate([[1.0, 2.0], [3.0]]), "genomes"),
        (lambda: task.record(np.zeros(18), tmp_path / "x.txt"), "path"),
    ]:
        with pytest.raises(neurogen.InputError, match=f"argument `{name}`"):
            call()
    with pytest.raises(neurogen.InputError, match="float32"):
        task.evaluate(np.full((1, 18), 1e39))
    with pytest.raises(neurogen.InputError, match="(?i)no such file"):
        neurogen.Task(settings=tmp_path / "missing.toml")
    # numpy scalars are the numbers they hold
    assert neurogen.Task("env2", overrides={"ga": {"population": np.int64(10)}}).genome_size == 18


def test_an_unnamed_task_is_named_as_the_cli_names_it(tmp_path):
    assert neurogen.Task("env3").name == "env3"
    assert neurogen.Task("env1", overrides={"mode": "modular"}).name == "env1-modular"
    small = tmp_path / "small.toml"
    small.write_text("[ga]\npopulation = 10\n")
    assert neurogen.Task(settings=small).name == "small"
    assert neurogen.Task("env3", settings=small).name == "small-env3"
    assert neurogen.Task("env3", overrides={"name": "mine"}).name == "mine"


def test_ctrl_c_stops_a_long_evaluation_soon(avoider):
    import os
    import signal

    task = neurogen.Task("env2", threads=1)
    genomes = np.repeat(avoider[None, :], 1_000_000, axis=0)  # about 30 s of lives on one thread
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        task.evaluate(genomes)
    assert time.perf_counter() - started < 8, "stopped within a batch or two of lives"


def test_an_evaluation_and_the_package_say_what_they_are(avoider):
    got = neurogen.Task("env2", lives=2).evaluate(np.vstack([avoider, np.zeros(18)]), seed=1)
    text = repr(got)
    assert text.startswith("Evaluation(2 genomes x 2 lives: best fitness ")
    assert f"{got.fitness.max():.4f}" in text and f"{got.robot_steps} robot-steps" in text
    assert neurogen.__version__ == "0.1.0"
    assert not {"os", "shutil", "subprocess", "Path"} & set(dir(neurogen))
