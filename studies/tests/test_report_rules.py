"""The rules that decide whether `make studies` passes (studies/report.py), and the contract of the
result files (studies/manifest.py, studies/schema/). Run by ctest as studies_report_rules."""
import json
import os
import sys

import pytest

STUDIES = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(STUDIES)
sys.path.insert(0, STUDIES)

import manifest as study_manifest  # noqa: E402
import report  # noqa: E402
import report_checks  # noqa: E402


def load(path):
    with open(os.path.join(ROOT, path)) as f:
        return json.load(f)


# ---- evaluate_check: one check on one entry ----


def test_relative_passes_within_and_fails_beyond_the_tolerance():
    check = {"relative": 0.01, "integrators": ["euler"]}
    assert report_checks.evaluate_check(check, {"euler": 41.6}, 41.7) == []
    failures = report_checks.evaluate_check(check, {"euler": 40.0}, 41.7)
    assert len(failures) == 1 and "euler" in failures[0] and "> 1.00%" in failures[0]


def test_relative_is_elementwise_on_arrays_and_fails_on_a_size_mismatch():
    check = {"relative": 0.05, "integrators": ["cvodes_bdf"]}
    assert report_checks.evaluate_check(check, {"cvodes_bdf": [3.06, 4.56, 5.97]}, [3.07, 4.57, 5.98]) == []
    assert report_checks.evaluate_check(check, {"cvodes_bdf": [3.06, 9.0, 5.97]}, [3.07, 4.57, 5.98])
    assert report_checks.evaluate_check(check, {"cvodes_bdf": [3.06, 4.56]}, [3.07, 4.57, 5.98])


def test_a_missing_integrator_fails():
    failures = report_checks.evaluate_check(
        {"relative": 0.1, "integrators": ["euler", "cvodes_bdf"]}, {"euler": 1.0}, 1.0
    )
    assert failures == ["no value for cvodes_bdf"]


def test_without_a_list_every_integrator_of_the_entry_is_checked_but_not_its_note():
    entry = {"euler": 1.0, "rk4": 2.0, "note": "text", "paper": 1.0}
    failures = report_checks.evaluate_check({"relative": 0.1}, entry, 1.0)
    assert len(failures) == 1 and failures[0].startswith("rk4")


def test_at_most_paper_allows_lower_values_and_the_slack():
    check = {"at_most_paper": True, "slack": 0.001, "integrators": ["euler"]}
    assert report_checks.evaluate_check(check, {"euler": 6.0}, 6.59) == []
    assert report_checks.evaluate_check(check, {"euler": 6.595}, 6.59) == []
    assert report_checks.evaluate_check(check, {"euler": 6.7}, 6.59)


def test_at_most_at_least_and_equals():
    assert report_checks.evaluate_check({"at_most": 10}, {"euler": [3.0, 9.9]}, None) == []
    assert report_checks.evaluate_check({"at_most": 10}, {"euler": [3.0, 10.1]}, None)
    assert report_checks.evaluate_check({"at_least": 115}, {"euler": 122}, None) == []
    assert report_checks.evaluate_check({"at_least": 115}, {"euler": 4}, None)
    assert report_checks.evaluate_check({"at_least": 115}, {"euler": "many"}, None)  # not a number: fails
    assert report_checks.evaluate_check({"equals": True}, {"euler": True}, None) == []
    assert report_checks.evaluate_check({"equals": True}, {"euler": False}, None)


def test_booleans_are_not_numbers():
    assert report_checks.numbers(True) is None
    assert report_checks.relative_difference(True, 1.0) is None
    assert report_checks.relative_difference(1.02, 1.0) == pytest.approx(0.02)


# ---- evaluate: the whole run ----


def owner(rid):
    return {"a": "study_a", "b": "study_b"}.get(rid.split(".")[0])


REFERENCE = {
    "a.x": {"value": 1.0, "source": "s", "what": "w", "check": {"relative": 0.01, "integrators": ["euler"]}},
    "a.claim": {
        "value": True,
        "source": "s",
        "what": "w",
        "check": {"equals": True, "integrators": ["euler"], "known_mismatch": "documented reason"},
    },
    "a.fig": {"value": None, "source": "s", "what": "w", "unchecked": "a figure: compare by eye"},
    "b.y": {"value": 2.0, "source": "s", "what": "w", "check": {"relative": 0.01, "integrators": ["euler"]}},
}
ACCEPTANCE = {"a.extra": {"what": "w", "check": {"at_least": 1, "integrators": ["euler"]}}}


def results(**overrides):
    base = {"a.x": {"euler": 1.001}, "a.claim": {"euler": True}, "a.fig": {"figure": "f.png"}, "a.extra": {"euler": 3}}
    base.update(overrides)
    return {k: v for k, v in base.items() if v is not None}


def test_a_run_passes_when_every_check_holds_and_ids_of_studies_not_run_are_not_covered():
    e = report_checks.evaluate(REFERENCE, ACCEPTANCE, results(), owner, {"study_a"})
    assert report_checks.passed(e)
    assert e["not_covered"] == ["b.y"]
    assert e["reproduced_now"] == ["a.claim"]  # a documented mismatch that now passes is reported


def test_a_failed_check_fails_the_run():
    e = report_checks.evaluate(REFERENCE, ACCEPTANCE, results(**{"a.x": {"euler": 1.5}}), owner, {"study_a"})
    assert not report_checks.passed(e) and e["failures"][0].startswith("a.x:")
    e = report_checks.evaluate(REFERENCE, ACCEPTANCE, results(**{"a.extra": {"euler": 0}}), owner, {"study_a"})
    assert not report_checks.passed(e) and e["failures"][0].startswith("a.extra:")


def test_a_known_mismatch_is_reported_but_not_fatal():
    e = report_checks.evaluate(REFERENCE, ACCEPTANCE, results(**{"a.claim": {"euler": False}}), owner, {"study_a"})
    assert report_checks.passed(e)
    assert [k[0] for k in e["known"]] == ["a.claim"] and e["outcome"]["a.claim"] == "known"


def test_a_missing_id_fails_the_run_even_in_quick_mode_where_values_are_not_checked():
    e = report_checks.evaluate(REFERENCE, ACCEPTANCE, results(**{"a.fig": None}), owner, {"study_a"}, quick=True)
    assert not report_checks.passed(e) and e["missing"] == ["a.fig"]
    e = report_checks.evaluate(
        REFERENCE, ACCEPTANCE, results(**{"a.x": {"euler": 99.0}}), owner, {"study_a"}, quick=True
    )
    assert report_checks.passed(e)


# ---- the contract ----


def test_the_repository_files_keep_their_contract():
    manifest = study_manifest.Manifest.load()
    reference, acceptance = load("paper/reference.json"), load("paper/acceptance.json")
    study_manifest.validate_reference(reference)
    study_manifest.validate_acceptance(acceptance)
    manifest.check_ids(reference, "reference.json")
    manifest.check_ids(acceptance, "acceptance.json")
    for program in manifest.programs():
        assert os.path.exists(os.path.join(STUDIES, program + ".cc")), program


def test_every_reference_id_is_in_exactly_one_scorecard_row():
    reference = load("paper/reference.json")
    rows = [rid for _, ids in report.SCORECARD for rid in ids]
    assert sorted(rows) == sorted(reference)


def test_a_result_file_with_an_absolute_path_or_a_bad_id_breaks_the_contract():
    good = {"fig2.linear": {"paper": None, "figure": "fig2_linear.png", "cvodes_bdf": {"J": 1.0}}}
    study_manifest.validate_result_file(good)
    with pytest.raises(study_manifest.ContractError, match="does not match|should not be valid|not valid"):
        study_manifest.validate_result_file({"fig2.linear": {"paper": None, "figure": "/home/me/fig.png"}})
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_result_file({"fig2.linear": {"paper": None, "x": [1, {"data": "/tmp/a.csv"}]}})
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_result_file({"NoPrefix": {"paper": None, "euler": 1}})
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_result_file({"a.b": {"euler": 1}})  # no "paper"


def test_a_reference_entry_needs_a_check_or_a_reason_and_only_known_check_rules():
    ok = {"a.b": {"value": 1, "source": "s", "what": "w", "unchecked": "why"}}
    study_manifest.validate_reference(ok)
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_reference({"a.b": {"value": 1, "source": "s", "what": "w"}})
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_reference(
            {"a.b": {"value": 1, "source": "s", "what": "w", "check": {"relative": 0.1, "approximately": True}}}
        )
    with pytest.raises(study_manifest.ContractError):
        study_manifest.validate_acceptance({"a.b": {"what": "w"}})


def manifest_data(**run_b):
    runs = [
        {"name": "a", "artifact": "A", "out": "a.json", "owns": [{"prefix": "a", "title": "A"}], "figures": []},
        dict(
            {"name": "b", "artifact": "B", "out": "sub/b.json", "owns": [{"prefix": "b", "title": "B"}], "figures": []},
            **run_b,
        ),
    ]
    return {"runs": runs}


def test_the_manifest_rejects_a_prefix_owned_twice_and_a_need_that_runs_later():
    study_manifest.Manifest(manifest_data())
    with pytest.raises(study_manifest.ContractError, match="owned by both"):
        study_manifest.Manifest(manifest_data(owns=[{"prefix": "a", "title": "again"}]))
    data = manifest_data()
    data["runs"][0]["needs"] = ["b"]
    with pytest.raises(study_manifest.ContractError, match="does not run before"):
        study_manifest.Manifest(data)


def test_rename_uses_the_longest_matching_prefix():
    rename = {"hop.": "hopsens.", "fig7.hopper": "hopsens.fig7"}
    assert study_manifest.rename_id("hop.push.survived", rename) == "hopsens.push.survived"
    assert study_manifest.rename_id("fig7.hopper", rename) == "hopsens.fig7"
    assert study_manifest.rename_id("table1.x", rename) == "table1.x"


def test_merge_renames_a_variant_relocates_its_paths_and_rejects_foreign_ids(tmp_path):
    manifest = study_manifest.Manifest(manifest_data(rename={"a.": "b."}))
    (tmp_path / "a.json").write_text(json.dumps({"a.x": {"paper": 1.0, "euler": 1.0}}))
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "f.png").write_bytes(b"")
    (tmp_path / "sub" / "b.json").write_text(json.dumps({"a.x": {"paper": 1.0, "euler": 2.0, "figure": "f.png"}}))
    merged, errors = report.merge(str(tmp_path), manifest, manifest.runs)
    assert errors == []
    assert merged["a.x"]["euler"] == 1.0
    assert merged["b.x"] == {"paper": None, "euler": 2.0, "figure": "sub/f.png"}
    (tmp_path / "a.json").write_text(json.dumps({"b.z": {"paper": None, "euler": 1.0}}))
    _, errors = report.merge(str(tmp_path), manifest, manifest.runs)
    assert any("not owned by run 'a'" in e for e in errors)


# ---- the scorecard's verdicts ----


def test_verdicts_name_the_tolerance_and_the_reasons():
    notes = report.Footnotes(limit=1000)
    ref = {"value": 34.4, "check": {"relative": 0.01, "integrators": ["euler", "cvodes_bdf"]}}
    text, _ = report.id_verdict(ref, {"euler": 34.18, "cvodes_bdf": 34.405}, notes)
    assert text == "Euler reproduced within 0.6%; cvodes_bdf reproduced"
    ref = {"value": 33.1, "unchecked": "the weights are ASSUMED"}
    text, _ = report.id_verdict(ref, {"euler": 4.3, "cvodes_bdf": 4.4}, notes)
    assert text == "differs, because the weights are ASSUMED"
    ref = {"value": True, "check": {"equals": True, "known_mismatch": "the gains are unstable"}}
    text, _ = report.id_verdict(ref, {"euler": False, "cvodes_bdf": False}, notes)
    assert text == "not reproduced, because the gains are unstable"
    _, only_input = report.id_verdict(
        {"value": [1, 2, 3], "unchecked": "an input"}, {"euler": [1, 2, 3], "cvodes_bdf": [1.0, 2.0, 3.0]}, notes
    )
    assert only_input


def test_long_reasons_become_numbered_notes_cited_once():
    notes = report.Footnotes(limit=10)
    assert notes.cite("short") == "short"
    assert notes.cite("a much longer reason") == "[1]"
    assert notes.cite("a much longer reason") == "[1]"
    assert notes.lines() == ["1. a much longer reason"]


def test_small_tables_flatten_nested_records():
    lines = report.small_table({"euler": {"hops": 4, "final_time": 2.5}, "cvodes_bdf": {"hops": 6}})
    assert lines[0] == "| case | hops | final_time |"
    assert lines[2] == "| euler | 4 | 2.5 |" and lines[3] == "| cvodes_bdf | 6 |  |"


# ---- end to end ----


def test_main_writes_the_report_and_exits_non_zero_on_a_failed_check(tmp_path):
    (tmp_path / "manifest.json").write_text(json.dumps(manifest_data()))
    reference = {k: v for k, v in REFERENCE.items()}
    (tmp_path / "reference.json").write_text(json.dumps(reference))
    (tmp_path / "acceptance.json").write_text(json.dumps(ACCEPTANCE))
    out = tmp_path / "generated"
    (out / "sub").mkdir(parents=True)
    with_paper = {k: dict(v, paper=REFERENCE.get(k, {}).get("value")) for k, v in results().items()}
    (out / "a.json").write_text(json.dumps(with_paper))
    (out / "sub" / "b.json").write_text(json.dumps({"b.y": {"paper": 2.0, "euler": 2.0}}))
    args = [
        "--results",
        str(out),
        "--reference",
        str(tmp_path / "reference.json"),
        "--acceptance",
        str(tmp_path / "acceptance.json"),
        "--manifest",
        str(tmp_path / "manifest.json"),
    ]
    assert report.main(args) == 0
    text = (out / "report.md").read_text()
    assert text.startswith("# Reproduction report") and "| paper artifact |" in text
    assert (out / "report_details.md").exists() and json.loads((out / "results.json").read_text())["b.y"]
    (out / "sub" / "b.json").write_text(json.dumps({"b.y": {"paper": 2.0, "euler": 3.0}}))
    assert report.main(args) == 1


# ---- the hopper's notes (studies/hopper_notes.py), written from its result file's numbers ----

import hopper_notes  # noqa: E402


def hopper_results():
    """The ids the hopper's notes read, for one integrator (euler), with round numbers."""
    run = {"termination": "time limit", "hops": 120, "final_time": 60.0, "mean_speed": 2.01}
    fall = {"termination": "fall", "hops": 7, "final_time": 3.456}
    r = {
        "hop.complete_timeopt.T": {"paper": [0.41, 0.487], "euler": [0.4, 0.5]},
        "hop.complete_timeopt.J": {"paper": 1.624, "euler": 2.0},
        "hop.complete_timeopt.J_running": {"paper": None, "euler": 1.0},
        "hop.complete_timeopt.J_via": {"paper": None, "euler": 0.5},
        "hop.complete_timeopt.J_terminal": {"paper": None, "euler": 0.5},
        "hop.complete_timeopt.gradient_norm": {"paper": None, "euler": 1.234e-7},
        "hop.passive.T": {"paper": None, "all": [0.41, 0.49]},
        "hop.ind_timeopt.T": {"paper": None, "euler": [0.42, 0.5]},
        "hop.ind_timeopt.stance": {"paper": None, "euler": 0.08},
        "hop.ind_timeopt.J": {"paper": None, "euler": 2.5},
        "hop.ind_timeopt.phase_costs": {"paper": None, "euler": [1.5, 1.0]},
        "hop.ind_timeopt.touchdown_leg_angle_deg": {"paper": None, "euler": 6.5},
        "hop.ind_fixed.phase_costs": {"paper": None, "euler": [1.75, 1.0]},
        "hop.ind_fixed.J": {"paper": None, "euler": 2.75},
        "hop.multicycle.passive_hops": {"paper": None, "simulator": 52},
        "hop.multicycle.complete_hops": {"paper": None, "euler": 120},
        "hop.multicycle.individual_hops": {"paper": None, "euler": 7},
        "hop.multicycle.complete_timeopt_time_based_radius": {"paper": None, "euler": 1.5},
        "hop.push.run": {"paper": None, "euler": run},
        "hop.push.complete_fixed_run": {"paper": None, "euler": fall},
        "hop.push.survived": {"paper": None, "euler": True},
        "hop.push_scale_scan": {
            "paper": None,
            "euler": {
                design: {
                    c: {"0.25": True, "0.5": True, "0.75": c != "ind_fixed", "1.25": False} for c in hopper_notes.CASES
                }
                for design in ("one_cycle", "periodic")
            },
        },
    }
    for case in hopper_notes.CASES:
        r[f"hop.multicycle.{case}_run"] = {"paper": None, "euler": run if "complete" in case else fall}
    return r


def test_hopper_notes_are_written_from_the_numbers():
    r = hopper_results()
    hopper_notes.add_notes(r)
    assert r["hop.complete_timeopt.T"]["note"] == (
        "euler: T_1 -2.4%, T_f +2.7% from the paper; from the passive start T_1 moved -10 ms and "
        "the stance 20 ms (to 100 ms against the paper's 77 ms); |dJ/dtau| 1.2e-07; passive gait "
        "(0.41, 0.49) s"
    )
    assert r["hop.complete_timeopt.J"]["note"].startswith(
        "euler: J 2 = running 50% + via 25% + terminal 25%. The paper's weights"
    )
    assert r["hop.multicycle.complete_hops"]["note"] == (
        "complete, time-optimized: euler: 120 hops, runs on for the whole 60 s at 2.01 m/s. "
        "Complete at the passive durations: euler: 120 hops, runs on for the whole 60 s at 2.01 "
        "m/s. Unpowered: 52 hops. Spectral radius of the time-based closed-loop cycle map (< 1: "
        "stable): euler: 1.5, so even repeated with time-based switching the one-cycle design "
        "does not stabilize its cycle. The paper: runs on stably"
    )
    assert "euler: falls after 7 hops (t = 3.46 s)" in r["hop.multicycle.individual_hops"]["note"]
    assert "euler: ? individual, ? complete" in r["hop.multicycle.individual_hops"]["note"]
    assert r["hop.push_scale_scan"]["note"].startswith(
        "euler: one_cycle: complete_timeopt 0.75 ind_timeopt 0.75 complete_fixed 0.75 ind_fixed " "0.5; periodic:"
    )
    assert r["hop.push.survived"]["note"] == (
        "euler: time-optimized controller runs on; at the passive durations falls at t = 3.46 s "
        "(pushes at 1.0 s and 2.0 s)"
    )
    assert "note" not in r["hop.push.run"]  # only the ids the notes explain


def test_a_hopper_file_the_notes_cannot_read_is_a_contract_error(tmp_path):
    r = hopper_results()
    del r["hop.passive.T"]
    manifest = study_manifest.Manifest.load(study_manifest.MANIFEST)
    run = manifest.run("hopper")
    (tmp_path / run["out"]).write_text(json.dumps(r))
    merged, errors = report.merge(str(tmp_path), manifest, [run])
    assert len(errors) == 1 and "the notes need id or entry 'hop.passive.T'" in errors[0]


# ---- the brachiation's notes (studies/brachiation_notes.py), from its result file's numbers ----

import brachiation_notes  # noqa: E402


def brachiation_results():
    """The ids the brachiation notes read, for euler and cvodes_bdf (in the file's sorted order),
    with round numbers; the paper's values as the study writes them."""
    return {
        "brach.J_ratio": {"paper": None, "cvodes_bdf": 2.5, "euler": 2.125},
        "brach.J_ratio_without_time_cost": {"paper": None, "cvodes_bdf": 3.0, "euler": 2.875},
        "brach.ind_fixed.J": {"paper": 94.65, "cvodes_bdf": 50.0, "euler": 42.5},
        "brach.ind_fixed.T": {"paper": [2.0, 2.6, 3.1, 3.75], "cvodes_bdf": [2.0, 2.6, 3.1, 3.75]},
        "brach.complete_timeopt.J": {"paper": 33.1, "cvodes_bdf": 20.0, "euler": 20.0},
        "brach.complete_timeopt.T": {"paper": [1.93, 2.55, 3.06, 3.66], "cvodes_bdf": [1.0, 3.5], "euler": [1.0, 3.25]},
        "brach.complete_timeopt.max_gripper_error_mm": {"paper": None, "cvodes_bdf": 1.25, "euler": 0.5},
        "brach.complete_timeopt.J_at_start_times": {"paper": None, "cvodes_bdf": 21.0, "euler": 22.5},
        "brach.complete_timeopt.start_durations": {
            "paper": None,
            "cvodes_bdf": [2.0, 0.6, 0.5, 0.65],
            "euler": [2.0, 0.6, 0.5, 0.65],
        },
        # The setup, as the study writes it.
        "brach.assumed": {
            "paper": None,
            "all": {
                "R1": [0.0001, 0.0001],
                "R2": 0.01,
                "Q_Tj": [700.0, 700.0, 1.0, 1.0],
                "Q_Tf": [700.0, 700.0, 1.0, 1.0],
                "w_T": 1.0,
                "nominal_step": 0.001,
                "first_guess": {"A": 1.0, "omega": 5.5, "c": 0.8},
            },
        },
        "brach.cvodes_tolerances": {"paper": None, "all": {"rtol": 1e-06, "atol": 1e-08}},
        "brach.strategy": {"paper": None, "all": "(the strategy in words)"},
        "brach.strategy_settings": {
            "paper": None,
            "all": {"fine_dt": 0.001, "coarse_dt": 0.01, "time_optimization": "lbfgs"},
        },
        "brach.zero_first_guess": {"paper": None, "euler": {"J": 318.75}},
        "brach.study_wall_time": {"paper": None, "all": 48.25},
    }


def test_brachiation_notes_are_written_from_the_numbers_as_the_study_wrote_them():
    r = brachiation_results()
    brachiation_notes.add_notes(r)
    assert r["brach.J_ratio"]["note"] == "J_ind_fixed / J_complete_timeopt; the paper's 94.65 / 33.10 = 2.86"
    assert r["brach.complete_timeopt.J"]["note"] == (
        "the cost weights are ASSUMED (docs/models.md Sec. 2; see brach.assumed), so absolute J is not "
        "comparable with the paper's; what must hold is the ratio J_ind_fixed / J_complete_timeopt: "
        "euler 2.12, cvodes_bdf 2.50 (paper 2.86); without the time cost w_T T_1: euler 2.88, cvodes_bdf 3.00"
    )
    assert r["brach.ind_fixed.J"]["note"].endswith(
        "same fixed switch times as the paper; ratio to the complete solution euler 2.12, cvodes_bdf 2.50 "
        "(paper 2.86)"
    )
    assert r["brach.complete_timeopt.T"]["note"] == (
        "switch instants of the ASSUMED cost's local optimum from the paper's times: T_f euler 3.250 s, "
        "cvodes_bdf 3.500 s (paper 3.660 s); largest gripper error at a bar euler 0.5 mm, cvodes_bdf 1.2 mm"
    )
    assert r["brach.complete_timeopt.J_at_start_times"]["note"].endswith(
        "warm-started integrator): euler 22.5000 at durations (2.000, 0.600, 0.500, 0.650); "
        "cvodes_bdf 21.0000 at durations (2.000, 0.600, 0.500, 0.650)"
    )
    assert r["brach.ind_fixed.T"]["note"] == "fixed by the task (the paper's times)"
    assert r["brach.assumed"]["note"] == (
        "ASSUMED (docs/models.md Sec. 2), not published: R1 = diag(0.0001, 0.0001), R2 = 0.01, Q_Tj = Q_Tf = "
        "diag(700, 700, 1, 1), w_T = 1, x0 = 0 (hanging at rest), nominal step 0.001 s; first guess "
        "qm1 = 1 sin(5.5 t), qm2 = 0.8 for the swing-up, qm1 = qm1(0+) cos(pi t/tau), qm2 = qm2(0+) after"
    )
    assert r["brach.cvodes_tolerances"]["note"] == "rtol 1e-06, atol 1e-08"
    assert r["brach.strategy"]["note"].startswith("euler at 0.001 s; adaptive integrators on a 0.01 s control grid")
    assert r["brach.strategy"]["note"].endswith(
        "time optimization by Ceres L-BFGS (free final time), alternating with warm-started iLQR"
    )
    assert r["brach.study_wall_time"]["note"] == "the whole study (every integrator, figures excluded): 48.2 s"


# ---- the formatters that mirror the studies' C++ (studies/report_format.py) ----

import report_format  # noqa: E402


def test_format_number_writes_as_the_studies_cpp_format_number():
    assert report_format.format_number(0.01) == "0.01"
    assert report_format.format_number(1e-6) == "1e-06"
    assert report_format.format_number(0.30000000000000004) == "0.3"
    assert report_format.format_number(16.0) == "16"
    assert report_format.format_number(6.575558920999) == "6.575558921"
    assert report_format.format_vector([53.081722041, 2.0]) == "[53.08172204, 2]"


# ---- the Table I study's notes (studies/table1_notes.py) ----

import table1_notes  # noqa: E402


def table1_results():
    """The ids the Table I notes read, for euler and cvodes_bdf, with round numbers."""
    return {
        "table1.step": {"paper": None, "all": 0.01},
        "table1.paper_descent": {"paper": None, "all": {"learning_rate": 0.003, "function_tolerance": 1e-06}},
        "table1.ind_fixed.J": {"paper": 2.0, "euler": 4.0, "cvodes_bdf": 2.5},
        "table1.complete_fixed.J": {"paper": 2.0, "euler": 4.0, "cvodes_bdf": 2.5},
        "table1.ind_timeopt.J": {"paper": 1.0, "euler": 1.0, "cvodes_bdf": 1.0},
        "table1.ind_timeopt.T": {"paper": [1.0, 2.0, 4.0], "euler": [1.0, 2.0, 4.2], "cvodes_bdf": [1.0, 2.0, 4.0]},
        "table1.complete_timeopt.J": {"paper": 1.0, "euler": 1.0, "cvodes_bdf": 1.0},
        "table1.complete_timeopt.T": {
            "paper": [1.0, 2.0, 4.0],
            "euler": [1.5, 2.0, 4.0],
            "cvodes_bdf": [1.0, 2.0, 5.0],
        },
        "table1.complete_timeopt_lbfgs.J": {"paper": None, "euler": 1.0},
        "table1.complete_timeopt_lbfgs.T": {"paper": None, "euler": [53.081722041, 54.0, 55.5]},
        "table1.ind_timeopt_lbfgs.J": {"paper": None, "euler": 1.0},
        "table1.complete_timeopt.J_at_paper_T": {"paper": None, "euler": 1.0},
        "table1.euler_endpoint_accurate.J": {"paper": None, "euler": 1.0, "cvodes_bdf": 2.0},
        "table1.stationary_point.J": {"paper": None, "rk4": 6.6},
        "table1.stationary_point.flat_direction_lowest": {"paper": None, "rk4": {"s": 0.30000000000000004, "J": 6.5}},
        "table1.stationary_point.vs_steps": {
            "paper": None,
            "rk4": [
                {"steps_per_phase": 25, "eigenvalues": [0.1, 2.0]},
                {"steps_per_phase": 400, "eigenvalues": [0.005, 2.0]},
            ],
        },
    }


def test_table1_notes_are_written_from_the_numbers_as_the_study_wrote_them():
    r = table1_results()
    table1_notes.add_notes(r)
    assert r["table1.ind_fixed.J"]["note"] == (
        "the paper's value is 20.00% from accurate integration (cvodes_bdf) and 50.00% from Euler at "
        "h = 0.01 s, whose O(h) bias is 60.00%"
    )
    assert r["table1.complete_timeopt.J"]["note"].startswith(
        "the paper's descent (28), eta = 0.003, stopped when an iteration lowers J by less than 1e-06 J;"
    )
    assert r["table1.complete_timeopt.T"]["note"] == (
        "with accurate integration (cvodes_bdf) the paper's descent stops within 25.0% of the paper's "
        "instants; on Euler at h = 0.01 s (h grows with the phase) it stops elsewhere: Euler's J* landscape "
        "differs, and with no time cost nothing holds the phases short"
    )
    assert r["table1.ind_timeopt.T"]["note"].endswith("it stops close by too")
    assert r["table1.euler_endpoint_accurate.J"]["note"].startswith(
        "J* at Euler's L-BFGS endpoint T = [53.08172204, 54, 55.5] on Euler and on accurate integration"
    )
    assert "J* falls again further out, to 6.5 at s = 0.3 s (table1_stationary.png, b)" in (
        r["table1.stationary_point.J"]["note"]
    )
    assert r["table1.stationary_point.vs_steps"]["note"].startswith(
        "smallest Hessian eigenvalue 0.1 at 25 steps per phase, 0.005 at 400: it shrinks by 20 for 16 times "
        "the steps (1/N would be 16);"
    )


def test_table1_notes_compare_with_the_paper_only_when_euler_and_cvodes_bdf_both_ran():
    r = table1_results()
    for rid in ("table1.ind_fixed.J", "table1.complete_fixed.J"):
        del r[rid]["cvodes_bdf"]
    table1_notes.add_notes(r)
    assert "note" not in r["table1.ind_fixed.J"] and "note" not in r["table1.complete_timeopt.T"]
    assert "note" in r["table1.complete_timeopt.J"]


# ---- the convergence study's notes (studies/convergence_notes.py) ----

import convergence_notes  # noqa: E402


def test_convergence_notes_name_the_ratio_s_tolerance_or_the_closest_point():
    r = {
        "conv.linear.euler_bias_at_paper_step": {"paper": None, "euler": 0.01, "paper_step": 0.01},
        "conv.work_precision.linear": {
            "paper": None,
            "cvodes_bdf": {"rtol": 1e-08, "relative_error": 5e-07},
            "rk4": {"step": 0.01, "relative_error": 1e-09},
        },
        "conv.work_precision_ratio.linear": {"paper": None, "cvodes_bdf": 2.0, "target": 3.0},
        "conv.brachiation.reference": {"paper": None, "tolerance": {"J": -2.0}},
        "conv.brachiation.J_error": {"paper": None, "cvodes_bdf": [4e-04, 2e-06, 3e-06]},
        "conv.brachiation.settings": {"paper": None, "cvodes_bdf": [1e-04, 1e-06, 1e-08]},
        "conv.work_precision.brachiation": {
            "paper": None,
            "cvodes_bdf": None,
            "rk4": {"step": 0.01, "relative_error": 2e-04},
        },
        "conv.work_precision_ratio.brachiation": {"paper": None, "cvodes_bdf": None, "target": 3.0},
        "conv.work_precision_steps.linear": {"paper": None, "cvodes_bdf": {"rtol": 1e-08}},
    }
    convergence_notes.add_notes(r)
    assert r["conv.linear.euler_bias_at_paper_step"]["note"] == (
        "relative error of Euler's J* at the paper's step 0.01 s against the continuous-time reference"
    )
    assert r["conv.work_precision_ratio.linear"]["note"] == (
        "wall time of cvodes_bdf at rtol 1e-08 (the cheapest of the sweep with |J* - J_ref| <= 1e-6 |J_ref|) "
        "over rk4's, both on the grid of step 0.01 s (J_ref: cvodes_bdf at rtol 1e-12 on that grid)"
    )
    assert r["conv.work_precision_ratio.brachiation"]["note"] == (
        "cvodes_bdf reached 1e-6 |J_ref| at no tolerance of the sweep (closest: 1e-06 at rtol 1e-06); "
        "rk4 on this grid misses 1e-6 |J_ref| (0.0002)"
    )
    assert r["conv.work_precision_steps.linear"]["note"].startswith("each control step of the solution")


# ---- the stiff study's notes (studies/stiff_notes.py) ----

import stiff_notes  # noqa: E402


def test_stiff_notes_read_the_levels_and_stiffness_from_the_ids_and_the_timing_from_the_file():
    r = {
        "stiff.solve_timing": {"paper": None, "all": {"repeats": 3, "max_repeat_seconds": 0.5}},
        "stiff.servo_ah0p1.sweep": {"paper": None, "rk4": []},
        "stiff.servo_ah0p1.cheapest_1e_5": {"paper": None, "best": None},
        "stiff.servo_ah0p1.cheapest_1e_4": {"paper": None, "best": None},
        "stiff.benchmark.radau5_vs_rk4_ah1000_1e_6": {"paper": None, "radau5": 0.5, "target": 1.0 / 30},
        "stiff.benchmark.radau5_vs_rk4_ah10_1e_6": {"paper": None, "radau5": 0.5, "target": None},
        "stiff.brach_a500.sweep": {"paper": None, "rk4": []},
        "stiff.timeopt_radau5.result": {"paper": None, "radau5": {"alpha_h": 1000}},
        "stiff.timeopt_radau5.termination": {"paper": None, "radau5": "CONVERGENCE"},
        "stiff.all_converged": {"paper": None, "radau5": True},
    }
    stiff_notes.add_notes(r)
    assert "(fastest of 3 repeats or more, up to 20, until 0.1 s of them; none after 0.5 s of them)" in (
        r["stiff.servo_ah0p1.sweep"]["note"]
    )
    assert r["stiff.servo_ah0p1.cheapest_1e_5"]["note"].startswith(
        "the cheapest configuration (wall time) with |J* - J_ref| <= 1e-05 J_ref that ends CONVERGENCE"
    )
    assert "|J* - J_ref| <= 0.0001 J_ref" in r["stiff.servo_ah0p1.cheapest_1e_4"]["note"]
    assert r["stiff.benchmark.radau5_vs_rk4_ah1000_1e_6"]["note"].endswith(
        "both reaching |J* - J_ref| <= 1e-06 J_ref at alpha h 1000, measured in the same run; the issue's "
        "target: at most 0.03333333333"
    )
    assert r["stiff.benchmark.radau5_vs_rk4_ah10_1e_6"]["note"].endswith(
        "at alpha h 10, measured in the same run; no target"
    )
    assert r["stiff.brach_a500.sweep"]["note"].startswith(
        "brachiation (the paper's model, Sec. IV-B) with the servo bandwidth 500 rad/s (the paper's: 50)"
    )
    assert r["stiff.timeopt_radau5.result"]["note"].startswith(
        "TemporalOptimizer with radau5 on the servo problem at alpha h 1000 (at the initial durations"
    )
    assert "note" not in r["stiff.solve_timing"]
