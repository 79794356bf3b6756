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
    out = subprocess.run([sys.executable, "-c", code], env=dict(os.environ), capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("iLQR: CONVERGENCE")
