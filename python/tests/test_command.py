"""The `neurogen` command that `pip install ./python` puts beside the interpreter is the program
itself: the same output, the same refusals and exit codes as the binary cargo builds."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from conftest import ROOT

COMMAND = Path(sys.executable).parent / "neurogen"


def both(neurogen_bin: Path, *args: str, cwd: Path) -> tuple[subprocess.CompletedProcess[str], ...]:
    """Runs the cargo-built program in `cwd/cargo` and the pip-installed command in `cwd/pip`."""
    cwd.mkdir(exist_ok=True)
    done = []
    for name, program in (("cargo", neurogen_bin), ("pip", COMMAND)):
        (cwd / name).mkdir()
        done.append(subprocess.run([str(program), *args], cwd=cwd / name, capture_output=True, text=True))
    return tuple(done)


def test_pip_installs_the_neurogen_command_and_it_is_the_program(tmp_path, neurogen_bin):
    assert COMMAND.is_file(), f"pip install ./python installed no neurogen command beside {sys.executable}"
    genome = ROOT / "assets" / "genomes" / "avoider.json"
    args = ("test", "--genome", str(genome), "--env", "env2", "--lives", "3", "--seed", "4")
    cargo, pip = both(neurogen_bin, *args, cwd=tmp_path)
    assert cargo.returncode == pip.returncode == 0, pip.stderr
    assert "avoider" in cargo.stdout, cargo.stdout
    assert pip.stdout == cargo.stdout
    for name in ("test.csv", "lives.csv"):
        assert (tmp_path / "pip" / "test-results" / name).read_bytes() == (tmp_path / "cargo" / "test-results" / name).read_bytes()


def test_the_command_refuses_bad_input_as_the_program_does(tmp_path, neurogen_bin):
    for case, args in enumerate((("evolve", "--config", "missing.toml"), ("evolve", "--population", "many"))):
        cargo, pip = both(neurogen_bin, *args, cwd=tmp_path / str(case))
        assert cargo.returncode == pip.returncode == 2, (args, pip.returncode, pip.stderr)
        assert pip.stderr == cargo.stderr
        assert not any((tmp_path / str(case) / "pip").iterdir()), f"neurogen {' '.join(args)} was refused but wrote"


def test_python_m_neurogen_runs_the_program():
    done = subprocess.run([sys.executable, "-m", "neurogen", "--version"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"neurogen {__import__('neurogen').__version__}"
