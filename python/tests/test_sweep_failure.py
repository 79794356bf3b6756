"""A sweep sample that fails on purpose is recorded with its message, the sweep completes, and a
rerun fills it in without rerunning the samples done (studies/sweep.py on a LocalCluster)."""
import json

from sweep_support import STUDIES, TOY, python_path, run_sweep, samples_of, sweep, write  # noqa: F401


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
