"""The README's three lines that import the module and solve a problem run as written."""
import os
import pathlib
import re
import subprocess
import sys


def test_readme_snippet_solves():
    readme = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    (code,) = re.findall(r"python3 -c '(import multiphase.*?)'\n", readme, re.S)
    assert len(code.strip().splitlines()) == 3
    out = subprocess.run(
        [sys.executable, "-c", code], env=dict(os.environ), capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("iLQR: CONVERGENCE")


def test_readme_replay_snippet_runs_and_replays():
    readme = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    (code,) = re.findall(r"```python\n(import numpy as np, multiphase as mp\n.*?)```", readme, re.S)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)  # prints T, the event time, the end
    T, run = namespace["T"], namespace["run"]
    assert len(run.events) == 1 and abs(run.events[0].time - T[0]) < 1e-3
    assert max(abs(run.final_state)) < 1e-2
