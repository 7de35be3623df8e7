"""`neurogen export`'s ONNX model is the net: run by onnxruntime on the inputs of relived lives
(10 in each of env1 to env3 for each Khepera controller kind, 10 starts in each of three mazes
for the maze policy), it gives the simulator's sums, outputs and wheels within float tolerance
and the same action at every step."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest

import neurogen
from conftest import run, write_genome

# Whole lives: the kill rule would end the random nets' spinning lives early.
WHOLE = {"kill": {"enabled": False}}
KINDS = {
    "perceptron": {"sensors": {"used": [0, 1, 2, 3, 4, 5]}, **WHOLE},
    "hidden": {"controller": {"hidden_units": 4, "recurrent": "hidden"}, **WHOLE},
    "wheels": {
        "controller": {"hidden_units": 3, "activation": "tanh", "recurrent": "output", "motors": "wheels"},
        **WHOLE,
    },
}


def toml_of(overrides: dict[str, object]) -> str:
    lines = []
    for key, value in overrides.items():
        if isinstance(value, dict):
            lines.append(f"[{key}]")
            lines.extend(f"{k} = {toml_value(v)}" for k, v in value.items())
        else:
            lines.insert(0, f"{key} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return str(v)


def exported(neurogen_bin: Path, tmp_path: Path, overrides: dict[str, object], size: int, seed: int):
    """Random genes under `overrides`, exported; the genes, the settings file and the model."""
    genes = np.random.default_rng(seed).uniform(-2, 2, size).astype(np.float32)
    config = tmp_path / "settings.toml"
    config.write_text(toml_of(overrides))
    genome = write_genome(tmp_path / "genome.json", genes.astype(np.float64))
    run(neurogen_bin, "export", "--genome", str(genome), "--config", str(config), "--out", "out", cwd=tmp_path)
    path = tmp_path / "out" / "neurogen_controller.onnx"
    model = onnx.load(str(path))
    onnx.checker.check_model(model, full_check=True)
    assert [(o.domain, o.version) for o in model.opset_import] == [("", 17)]
    return genes, config, ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_the_onnx_model_of_each_khepera_controller_is_the_simulators_net(
    neurogen_bin: Path, tmp_path: Path, kind: str
) -> None:
    overrides = KINDS[kind]
    size = neurogen.Task(overrides=overrides).genome_size
    genes, config, session = exported(neurogen_bin, tmp_path, overrides, size, seed=3)
    inputs = [i.name for i in session.get_inputs()]
    outputs = [o.name for o in session.get_outputs()]
    recurrent = "context" in inputs
    assert outputs[:4] == ["sums", "outputs", "action", "wheels_mm_per_s"]
    assert recurrent == (kind != "perceptron") and ("context_out" in outputs) == recurrent
    seen = set()
    steps = 0
    for env in ["env1", "env2", "env3"]:
        task = neurogen.Task(env, settings=str(config))
        for life in range(10):
            lived = task.relive(genes, seed=life + 1)
            context = np.zeros((1, session.get_inputs()[1].shape[1]), np.float32) if recurrent else None
            for k, x in enumerate(lived["inputs"]):
                feed = {"inputs": x[None, :].astype(np.float32)}
                if recurrent:
                    feed["context"] = context
                got = dict(zip(outputs, session.run(None, feed)))
                where = f"{kind}, {env} life {life} step {k}"
                assert got["action"][0] == lived["action"][k], where
                np.testing.assert_allclose(got["sums"][0], lived["sums"][k], rtol=1e-5, atol=1e-5, err_msg=where)
                np.testing.assert_allclose(got["outputs"][0], lived["outputs"][k], atol=1e-5, err_msg=where)
                np.testing.assert_allclose(got["wheels_mm_per_s"][0], lived["wheels"][k], atol=1e-3, err_msg=where)
                if recurrent:
                    context = got["context_out"]
                seen.add(tuple(np.round(lived["outputs"][k], 2)))
                steps += 1
    # Whole lives, whose outputs change (two actions at least, or wheels that change speed).
    assert steps == 30 * task.life_steps and len(seen) >= 2, (steps, seen)


def test_the_onnx_model_of_a_maze_policy_is_the_steppers_policy(neurogen_bin: Path, tmp_path: Path) -> None:
    for map_name in ["kheperax-standard", "kheperax-pointmaze", "kheperax-snake"]:
        folder = tmp_path / map_name
        folder.mkdir()
        overrides = {"task": "maze", "maze": {"map": map_name, "episode_steps": 120}}
        task = neurogen.Task(overrides=overrides)
        genes, _, session = exported(neurogen_bin, folder, overrides, task.genome_size, seed=5)
        assert [i.name for i in session.get_inputs()] == ["observation"]
        assert [o.name for o in session.get_outputs()] == ["sums", "actions", "wheel_steps_mm"]
        (x0, x1), (y0, y1) = task.descriptor_bounds
        draws = np.random.default_rng(9)
        lives = 0
        while lives < 10:
            pose = (float(draws.uniform(x0, x1)), float(draws.uniform(y0, y1)), float(draws.uniform(-180, 180)))
            try:
                lived = task.relive(genes, pose=pose)
            except neurogen.InputError:
                continue  # a start inside a wall
            lives += 1
            batch = lived["inputs"].astype(np.float32)
            _, actions, wheels = session.run(None, {"observation": batch})
            np.testing.assert_allclose(actions, lived["outputs"], atol=1e-5, err_msg=f"{map_name} from {pose}")
            np.testing.assert_allclose(wheels, lived["wheels"], atol=1e-4, err_msg=f"{map_name} from {pose}")
