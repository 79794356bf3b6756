"""The uncertainty sweeps on Dask (studies/sweep.py): the shipped definitions validate and bad
ones are refused with the field, what was expected and what was given; the samples' values are
deterministic per index; a 3-sample sweep of a real model (brachiation, coarse steps) on a
2-worker LocalCluster, and a changed definition that does not reuse its samples."""
import json

import pytest

from sweep_support import STUDIES, TOY, python_path, run_sweep, samples_of, sweep, write  # noqa: F401


def test_the_shipped_definitions_validate():
    for name in ("hopper_claims", "brachiation_ratio"):
        definition = sweep.load(name)
        assert definition["name"] == name
        small = sweep.effective(definition, small=True)
        assert small["name"] == name + "_small" and small["samples"] == 8
        assert sweep.definition_hash(small) != sweep.definition_hash(sweep.effective(definition))
        # The sample count is not part of the hash: more samples extend the same directory.
        assert sweep.definition_hash(sweep.effective(definition, samples=3)) == sweep.definition_hash(
            sweep.effective(definition)
        )


@pytest.mark.parametrize(
    "change, message",
    [
        ({"model": "walker"}, r"model: expected one of brachiation, hopper, toy, got \"walker\""),
        ({"samples": 0}, r"samples: expected at least 1, got 0"),
        ({"samples": "8"}, r"samples: expected an integer, got \"8\""),
        (
            {"vary": [{"name": "c", "distribution": "log_uniform", "factor": 10}]},
            r"vary\[0\].name: expected a value of the toy model: a, b, got \"c\"",
        ),
        (
            {"vary": [{"name": "a", "distribution": "normal", "factor": 10}]},
            r"vary\[0\].distribution: expected one of uniform_relative, log_uniform, got \"normal\"",
        ),
        (
            {"vary": [{"name": "a", "distribution": "log_uniform", "factor": 0.5}]},
            r"vary\[0\].factor: expected a number >= 1, got 0.5",
        ),
        (
            {"vary": [{"name": "a", "distribution": "uniform_relative", "relative": 1.5}]},
            r"vary\[0\].relative: expected a fraction in \[0, 1\), got 1.5",
        ),
        ({"record": ["z"]}, r"record\[0\]: expected a quantity of the toy model: y, positive, pid, got \"z\""),
        ({"options": {"sleep": "long"}}, r"options.sleep: expected a number, got \"long\""),
        ({"extra": 1}, r"extra: expected one of the fields"),
    ],
)
def test_a_bad_definition_names_the_field_expected_and_actual(change, message):
    with pytest.raises(sweep.DefinitionError, match=message):
        sweep.validate({**TOY, **change}, "toy.json")


def test_sample_values_are_deterministic_per_index():
    import sweep_models
    import sweep_statistics

    model = sweep_models.MODELS["toy"]
    a = [sweep.sample_values(TOY, model, i) for i in range(3)]
    assert a == [sweep.sample_values(TOY, model, i) for i in range(3)]
    assert len({seed for seed, _, _ in a}) == 3
    for _, factors, values in a:
        assert 0.5 <= factors["a"] <= 1.5 and 0.1 <= factors["b"] <= 10
        assert values["b"] == pytest.approx([factors["b"], 2 * factors["b"]])
    assert sweep_statistics.wilson(0, 8)[0] == 0.0 and sweep_statistics.wilson(8, 8)[1] == 1.0
    lo, hi = sweep_statistics.wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)


def test_a_three_sample_brachiation_sweep_on_a_two_worker_local_cluster(tmp_path):
    definition = {
        "name": "brach3",
        "model": "brachiation",
        "samples": 3,
        "seed": 3,
        "integrator": "euler",
        "vary": [
            {"name": "R2", "distribution": "log_uniform", "factor": 10},
            {"name": "w_T", "distribution": "log_uniform", "factor": 10},
        ],
        "options": {"step": 0.02, "bars": 2, "ilqr_iterations": 10, "outer_iterations": 1},
        "record": ["J_ratio", "complete.T", "complete.bars_reached", "ind_fixed.T"],
    }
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
