"""What the sweep tests share (test_sweep*.py): studies/sweep.py run as a program, the
samples it wrote, a toy definition."""
import json
import os
import pathlib
import subprocess
import sys

from conftest import build_dir

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUDIES = ROOT / "studies"
SWEEP = STUDIES / "sweep.py"
sys.path.insert(0, str(STUDIES))
import sweep  # noqa: E402, F401  (the tests import it from here)


def python_path():
    return str(build_dir() / "python")


def write(path, definition):
    path.write_text(json.dumps(definition))
    return path


def run_sweep(definition_file, out, *extra, timeout=120):
    env = dict(os.environ, MULTIPHASE_PYTHON_PATH=python_path())
    return subprocess.run(
        [sys.executable, str(SWEEP), str(definition_file), "--out", str(out), *extra],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


def samples_of(out, name):
    directories = list((out / name).glob("samples-*"))
    assert len(directories) == 1, directories
    return {int(p.stem): json.loads(p.read_text()) for p in directories[0].glob("[0-9]*.json")}


TOY = {
    "name": "toy",
    "model": "toy",
    "samples": 3,
    "seed": 5,
    "integrator": "none",
    "vary": [
        {"name": "a", "distribution": "uniform_relative", "relative": 0.5},
        {"name": "b", "distribution": "log_uniform", "factor": 10},
    ],
    "record": ["y", "positive", "pid"],
}
