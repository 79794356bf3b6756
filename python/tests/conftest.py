"""Shared fixtures of the multiphase pytest suite (ctest runs each file as python_<file>).

ctest sets PYTHONPATH to build/python and MULTIPHASE_TABLE1_RESULT to the result file of the
C++ study's quick run (studies/table1_linear.cc). Run by hand, the suite finds the build tree
from the imported module and runs that study itself.
"""
import json
import os
import pathlib
import subprocess

import pytest

import multiphase


def build_dir():
    """The build tree: MULTIPHASE_BUILD_DIR, or the one the module was imported from."""
    if "MULTIPHASE_BUILD_DIR" in os.environ:
        return pathlib.Path(os.environ["MULTIPHASE_BUILD_DIR"])
    return pathlib.Path(multiphase.__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def table1_result(tmp_path_factory):
    """The C++ study's quick Table I result file (step 0.05 s, one thread), as a dict."""
    path = os.environ.get("MULTIPHASE_TABLE1_RESULT")
    if path is None:
        study = build_dir() / "studies" / "table1_linear"
        if not study.exists():
            pytest.skip(f"no C++ study program at {study} (configure with the studies on)")
        path = tmp_path_factory.mktemp("table1") / "table1_linear.json"
        subprocess.run(
            [str(study), "--quick", "--threads", "1", "--no-plots", "--out", str(path)], check=True, capture_output=True
        )
    with open(path) as f:
        return json.load(f)
