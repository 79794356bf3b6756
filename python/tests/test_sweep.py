"""The uncertainty sweeps on Dask (studies/sweep.py): the shipped definitions validate and bad
ones are refused with the field, what was expected and what was given; a 3-sample sweep of a
real model (brachiation, coarse steps) on a 2-worker LocalCluster; a sample failing on purpose
is recorded, the sweep completes, a rerun fills it in and leaves the done ones alone; the same
sweep sent with --scheduler to a scheduler and two workers started here as subprocesses."""
import json
import os
import pathlib
import subprocess
import sys
import time

import pytest

from conftest import build_dir

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUDIES = ROOT / "studies"
SWEEP = STUDIES / "sweep.py"
sys.path.insert(0, str(STUDIES))
import sweep  # noqa: E402


def python_path():
    return str(build_dir() / "python")


def write(path, definition):
    path.write_text(json.dumps(definition))
    return path


def run_sweep(definition_file, out, *extra, timeout=120):
    env = dict(os.environ, MULTIPHASE_PYTHON_PATH=python_path())
    return subprocess.run([sys.executable, str(SWEEP), str(definition_file), "--out", str(out),
                           *extra], capture_output=True, text=True, timeout=timeout, env=env)


def samples_of(out, name):
    directories = list((out / name).glob("samples-*"))
    assert len(directories) == 1, directories
    return {int(p.stem): json.loads(p.read_text()) for p in directories[0].glob("[0-9]*.json")}


TOY = {"name": "toy", "model": "toy", "samples": 3, "seed": 5, "integrator": "none",
       "vary": [{"name": "a", "distribution": "uniform_relative", "relative": 0.5},
                {"name": "b", "distribution": "log_uniform", "factor": 10}],
       "record": ["y", "positive", "pid"]}


def test_the_shipped_definitions_validate():
    for name in ("hopper_claims", "brachiation_ratio"):
        definition = sweep.load(name)
        assert definition["name"] == name
        small = sweep.effective(definition, small=True)
        assert small["name"] == name + "_small" and small["samples"] == 8
        assert sweep.definition_hash(small) != sweep.definition_hash(sweep.effective(definition))
        # The sample count is not part of the hash: more samples extend the same directory.
        assert sweep.definition_hash(sweep.effective(definition, samples=3)) == \
            sweep.definition_hash(sweep.effective(definition))


@pytest.mark.parametrize("change, message", [
    ({"model": "walker"}, r"model: expected one of brachiation, hopper, toy, got \"walker\""),
    ({"samples": 0}, r"samples: expected at least 1, got 0"),
    ({"samples": "8"}, r"samples: expected an integer, got \"8\""),
    ({"vary": [{"name": "c", "distribution": "log_uniform", "factor": 10}]},
     r"vary\[0\].name: expected a value of the toy model: a, b, got \"c\""),
    ({"vary": [{"name": "a", "distribution": "normal", "factor": 10}]},
     r"vary\[0\].distribution: expected one of uniform_relative, log_uniform, got \"normal\""),
    ({"vary": [{"name": "a", "distribution": "log_uniform", "factor": 0.5}]},
     r"vary\[0\].factor: expected a number >= 1, got 0.5"),
    ({"vary": [{"name": "a", "distribution": "uniform_relative", "relative": 1.5}]},
     r"vary\[0\].relative: expected a fraction in \[0, 1\), got 1.5"),
    ({"record": ["z"]}, r"record\[0\]: expected a quantity of the toy model: y, positive, pid, got \"z\""),
    ({"options": {"sleep": "long"}}, r"options.sleep: expected a number, got \"long\""),
    ({"extra": 1}, r"extra: expected one of the fields"),
])
def test_a_bad_definition_names_the_field_expected_and_actual(change, message):
    with pytest.raises(sweep.DefinitionError, match=message):
        sweep.validate({**TOY, **change}, "toy.json")


def test_sample_values_are_deterministic_per_index():
    import sweep_models
    model = sweep_models.MODELS["toy"]
    a = [sweep.sample_values(TOY, model, i) for i in range(3)]
    assert a == [sweep.sample_values(TOY, model, i) for i in range(3)]
    assert len({seed for seed, _, _ in a}) == 3
    for _, factors, values in a:
        assert 0.5 <= factors["a"] <= 1.5 and 0.1 <= factors["b"] <= 10
        assert values["b"] == pytest.approx([factors["b"], 2 * factors["b"]])
    assert sweep.wilson(0, 8)[0] == 0.0 and sweep.wilson(8, 8)[1] == 1.0
    lo, hi = sweep.wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)


def test_a_three_sample_brachiation_sweep_on_a_two_worker_local_cluster(tmp_path):
    definition = {"name": "brach3", "model": "brachiation", "samples": 3, "seed": 3,
                  "integrator": "euler",
                  "vary": [{"name": "R2", "distribution": "log_uniform", "factor": 10},
                           {"name": "w_T", "distribution": "log_uniform", "factor": 10}],
                  "options": {"step": 0.02, "bars": 2, "ilqr_iterations": 10, "outer_iterations": 1},
                  "record": ["J_ratio", "complete.T", "complete.bars_reached", "ind_fixed.T"]}
    path = write(tmp_path / "brach3.json", definition)
    out = tmp_path / "out"
    r = run_sweep(path, out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "LocalCluster of 2 workers" in r.stderr and "3 done, 0 failed, 0 remaining" in r.stderr
    samples = samples_of(out, "brach3")
    assert sorted(samples) == [0, 1, 2]
    for s in samples.values():
        assert s["status"] == "ok", s
        assert s["result"]["J_ratio"] > 0 and len(s["result"]["complete.T"]) == 2
        assert s["result"]["ind_fixed.T"] == pytest.approx([2.0, 2.6])
    summary = json.loads((out / "brach3" / "summary.json").read_text())
    assert summary["ok"] == 3 and summary["failed"] == 0 and summary["missing"] == 0
    assert summary["distributions"]["J_ratio"]["n"] == 3
    assert summary["outcomes"]["J_ratio_above_1"]["n"] == 3
    assert (out / "brach3" / "brach3_scatter.png").exists()
    # A changed definition does not reuse the old samples: a new directory, all rerun.
    definition["options"]["bars"] = 1
    write(path, definition)
    r = run_sweep(path, out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "(0 done before, 3 to run)" in r.stderr
    assert len(list((out / "brach3").glob("samples-*"))) == 2


def test_a_failing_sample_is_recorded_and_a_rerun_fills_it_in(tmp_path):
    marker = tmp_path / "fail"
    marker.touch()
    definition = {**TOY, "name": "toyfail", "options": {"fail_indices": [1], "fail_marker": str(marker)}}
    path = write(tmp_path / "toyfail.json", definition)
    out = tmp_path / "out"
    r = run_sweep(path, out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "2 done, 1 failed, 0 remaining" in r.stderr
    samples = samples_of(out, "toyfail")
    assert samples[1]["status"] == "failed"
    assert "sample 1 fails on purpose" in samples[1]["error"]
    assert "RuntimeError" in samples[1]["traceback"]
    summary = json.loads((out / "toyfail" / "summary.json").read_text())
    assert summary["failed"] == 1 and summary["failures"][0]["index"] == 1
    done = {i: samples[i]["result"] for i in (0, 2)}

    marker.unlink()
    r = run_sweep(path, out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert "(2 done before, 1 to run)" in r.stderr
    samples = samples_of(out, "toyfail")
    assert all(s["status"] == "ok" for s in samples.values())
    assert {i: samples[i]["result"] for i in (0, 2)} == done  # not rerun (same worker pid)
    summary = json.loads((out / "toyfail" / "summary.json").read_text())
    assert summary["ok"] == 3 and summary["failed"] == 0


def test_the_sweep_runs_on_a_scheduler_and_workers_started_by_hand(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([python_path(), str(STUDIES)]),
               OMP_NUM_THREADS="1")
    scheduler_file = tmp_path / "scheduler.json"
    processes = [subprocess.Popen(
        [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", "0",
         "--no-dashboard", "--scheduler-file", str(scheduler_file)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.time() + 30
        while not scheduler_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        for _ in range(2):
            processes.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        import distributed
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=30)
        definition = {**TOY, "name": "toyremote", "samples": 4, "options": {"sleep": 0.3}}
        path = write(tmp_path / "toyremote.json", definition)
        out = tmp_path / "out"
        r = run_sweep(path, out, "--scheduler", address)
        assert r.returncode == 0, r.stderr
        assert f"on {address}" in r.stderr and "4 done, 0 failed, 0 remaining" in r.stderr
        samples = samples_of(out, "toyremote")
        assert all(s["status"] == "ok" for s in samples.values())
        # The work ran in the workers started here (no nanny: the worker is the process).
        pids = {s["result"]["pid"] for s in samples.values()}
        assert pids <= {p.pid for p in processes[1:]}, pids
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in processes:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()

