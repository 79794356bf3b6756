"""A sweep runs what the study runs: one hopper and one brachiation sample of the sweep models
(studies/sweep_models/) at the default values, with the sizes of the C++ study's --quick mode,
give the numbers of that study's quick run on euler (studies/hopper.cc, studies/brachiation.cc),
to the bit. So the sweeps' fractions answer the questions of the studies, not of a look-alike.

The study programs are found in the build tree (conftest.build_dir: MULTIPHASE_BUILD_DIR, which
ctest sets); without them the tests skip."""
import json
import subprocess

import pytest

import multiphase as mp
from conftest import build_dir
from sweep_support import sweep  # noqa: F401  (puts studies/ on sys.path)

import sweep_models  # noqa: E402


def study_quick_run(program, tmp_path):
    """The study's result file from `--quick` on euler, one thread."""
    binary = build_dir() / "studies" / program
    if not binary.exists():
        pytest.skip(f"no C++ study program at {binary} (configure with the studies on)")
    out = tmp_path / f"{program}.json"
    subprocess.run(
        [str(binary), "--quick", "--integrator", "euler", "--threads", "1", "--no-plots", "--out", str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    return json.loads(out.read_text())


def sample_at_defaults(name, sizes):
    """The model's quantities at its default values, its options overridden by `sizes`."""
    model = sweep_models.MODELS[name]
    values = {v: varied.default() for v, varied in model.varied.items()}
    options = {**model.options, **sizes, "integrator": "euler"}
    return model.run(options, values, 0)


def test_a_hopper_sample_at_the_defaults_is_the_quick_study(tmp_path):
    study = study_quick_run("hopper", tmp_path)
    # hopper.cc's --quick: a 5 ms step, 4 time-optimization iterations, 4 s runs, 3 s pushes.
    out = sample_at_defaults(
        "hopper", {"dt": 5e-3, "temporal_max_iterations": 4, "multicycle_time": 4.0, "push_time": 3.0}
    )

    def euler(rid):
        return study[rid]["euler"]

    assert out["k_h"] == study["hop.passive.k_h"]["all"] and out["k_r"] == study["hop.passive.k_r"]["all"]
    assert out["complete.T"] == euler("hop.complete_timeopt.T")
    assert out["complete.J"] == euler("hop.complete_timeopt.J")
    assert out["individual.T"] == euler("hop.ind_timeopt.T")
    assert out["individual.J"] == euler("hop.ind_timeopt.J")
    # The one-cycle gains (the paper's controller) and the periodic ones, on both cycles.
    assert out["one_cycle.complete.hops"] == euler("hop.multicycle.complete_hops")
    assert out["one_cycle.individual.hops"] == euler("hop.multicycle.individual_hops")
    assert out["one_cycle.complete.runs_on"] == (
        euler("hop.multicycle.complete_timeopt_run")["termination"] == "time limit"
    )
    assert out["one_cycle.individual.runs_on"] == (
        euler("hop.multicycle.ind_timeopt_run")["termination"] == "time limit"
    )
    assert out["one_cycle.complete.push_survived"] == euler("hop.push.survived")
    for design in ("periodic", "periodic_bryson"):
        for case, short in (("complete_timeopt", "complete"), ("ind_timeopt", "individual")):
            assert out[f"{design}.{short}.hops"] == euler(f"hop.{design}.hops")[case], (design, case)
            assert out[f"{design}.{short}.push_survived"] == euler(f"hop.{design}.push_survived")[case], (design, case)


def test_a_brachiation_sample_at_the_defaults_is_the_quick_study(tmp_path):
    study = study_quick_run("brachiation", tmp_path)
    model = sweep_models.MODELS["brachiation"]
    # brachiation.cc's --quick: Euler's step at least 5 ms, at most 2 outer and 25 iLQR iterations.
    out = sample_at_defaults(
        "brachiation",
        {
            "step": max(mp.BrachiationTaskParameters().step, 5e-3),
            "outer_iterations": min(model.options["outer_iterations"], 2),
            "ilqr_iterations": min(model.options["ilqr_iterations"], 25),
        },
    )

    def euler(rid):
        return study[rid]["euler"]

    assert out["ind_fixed.T"] == euler("brach.ind_fixed.T")
    assert out["ind_fixed.J"] == euler("brach.ind_fixed.J")
    assert out["complete.T"] == euler("brach.complete_timeopt.T")
    assert out["complete.J"] == euler("brach.complete_timeopt.J")
    assert out["J_ratio"] == euler("brach.J_ratio")
    assert out["ind_fixed.max_gripper_error_mm"] == euler("brach.ind_fixed.max_gripper_error_mm")
    assert out["complete.max_gripper_error_mm"] == euler("brach.complete_timeopt.max_gripper_error_mm")
    assert out["complete.bars_reached"] == euler("brach.complete_timeopt.bars_reached")
