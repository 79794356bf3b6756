"""Writes paper/generated/results.json, report.md and report_details.md from the studies' result
files.

report.md answers first: a scorecard with one row per artifact of the paper (the paper's value,
Euler, cvodes_bdf, a verdict), then what this project adds beyond the paper, then every figure
once. report_details.md holds the per-id tables, every extra quantity included.

The run passes when every result file, paper/reference.json, paper/acceptance.json and the
manifest keep their contract (studies/schema/), every id of reference.json owned by a study
that ran is present, and every check holds (a check with "known_mismatch" is a documented
mismatch with the paper: reported, not fatal). With --quick (the test suite's small sizes) the
values are not checked. Exits 1 when the run does not pass.

Usage: report.py --results <dir> [--reference paper/reference.json]
                 [--acceptance paper/acceptance.json] [--runs <name> ...] [--quick]
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import manifest as study_manifest  # noqa: E402
import brachiation_notes  # noqa: E402
import convergence_notes  # noqa: E402
import hopper_notes  # noqa: E402
import stiff_notes  # noqa: E402
import table1_notes  # noqa: E402
from report_checks import check_target, evaluate, evaluate_check, passed, relative_difference  # noqa: E402
from report_format import INTEGRATOR_ORDER, META_KEYS, fmt  # noqa: E402
from report_sweeps import sweeps_section  # noqa: E402

ROOT = os.path.dirname(HERE)
SCORE_INTEGRATORS = ("euler", "cvodes_bdf")
# Relative differences up to this are "reproduced" without a qualifier.
EXACT = 0.005

# One row per artifact of the paper: (artifact, ids of reference.json shown and judged). Every
# id of reference.json appears in exactly one row (tested in studies/tests).
SCORECARD = [
    ("Table I (1): individual, fixed T", ["table1.ind_fixed.T", "table1.ind_fixed.J"]),
    ("Table I (2): individual, time opt.", ["table1.ind_timeopt.T", "table1.ind_timeopt.J"]),
    ("Table I (3): complete, fixed T", ["table1.complete_fixed.T", "table1.complete_fixed.J"]),
    ("Table I (4): complete, time opt.", ["table1.complete_timeopt.T", "table1.complete_timeopt.J"]),
    ("Fig. 2: linear system trajectories", ["fig2.linear"]),
    ("Brachiation: complete, time opt.", ["brach.complete_timeopt.T", "brach.complete_timeopt.J"]),
    ("Brachiation: individual, fixed T", ["brach.ind_fixed.T", "brach.ind_fixed.J"]),
    ("Fig. 4: brachiation movement", ["fig4.brachiation"]),
    ("Fig. 5: brachiation running cost", ["fig5.brachiation"]),
    ("Hopper: complete cycle, time opt.", ["hop.complete_timeopt.T", "hop.complete_timeopt.J"]),
    ("Hopper: individual, time opt.", ["hop.ind_timeopt.T", "hop.ind_timeopt.stance", "hop.ind_timeopt.J"]),
    ("Hopper: many cycles, event-based", ["hop.multicycle.complete_hops", "hop.multicycle.individual_hops"]),
    ("Hopper: the two pushes", ["hop.push.survived"]),
    ("Fig. 7: hopper under pushes", ["fig7.hopper"]),
]


# The notes of a study's ids, written from the numbers of its result file, per program.
NOTES = {
    "table1_linear": table1_notes.add_notes,
    "brachiation": brachiation_notes.add_notes,
    "hopper": hopper_notes.add_notes,
    "convergence": convergence_notes.add_notes,
    "stiff_servo": stiff_notes.add_notes,
}
# Who writes the lines of "What this project adds", in this order.
BEYOND_THE_PAPER = (convergence_notes, table1_notes, hopper_notes)


# ---- values ----


def is_structured(value):
    """A value that needs a small table of its own: a dict, or a list holding dicts or lists."""
    return isinstance(value, dict) or (isinstance(value, list) and any(isinstance(v, (dict, list)) for v in value))


# ---- merging ----


def merge(results_dir, manifest, runs):
    """Reads the result file of every run (validating it), applies the run's renames, and makes
    paths relative to results_dir. Returns (merged results, contract errors)."""
    merged, errors = {}, []
    for run in runs:
        path = os.path.join(results_dir, run["out"])
        if not os.path.exists(path):
            errors.append(f"{run['out']}: missing (run '{run['name']}' wrote no result file)")
            continue
        with open(path) as f:
            try:
                data = json.load(f)
            except json.JSONDecodeError as e:
                errors.append(f"{run['out']}: not JSON ({e})")
                continue
        try:
            study_manifest.validate_result_file(data, run["out"])
        except study_manifest.ContractError as e:
            errors.append(str(e))
            continue
        if run["program"] in NOTES:  # before the renames: a variant's notes on its own numbers
            try:
                NOTES[run["program"]](data)
            except (KeyError, IndexError, TypeError) as e:
                errors.append(f"{run['out']}: the notes need id or entry {e}, which is missing or malformed")
                continue
        subdir = os.path.dirname(run["out"])
        for rid, entry in data.items():
            new_id = study_manifest.rename_id(rid, run["rename"])
            if new_id != rid:
                entry = dict(entry, paper=None)  # a variant's ids are not the paper's
            if subdir:
                entry = relocate(entry, os.path.join(results_dir, subdir), subdir)
            if manifest.owner(new_id) != run["name"]:
                errors.append(f"{run['out']}: id {new_id} is not owned by run '{run['name']}' (studies/manifest.json)")
            merged.setdefault(new_id, {}).update(entry)
    return merged, errors


def relocate(value, directory, subdir):
    """Relative paths of files inside `directory` become relative to its parent results dir."""
    if isinstance(value, dict):
        return {k: relocate(v, directory, subdir) for k, v in value.items()}
    if isinstance(value, list):
        return [relocate(v, directory, subdir) for v in value]
    if isinstance(value, str) and "/" not in value and "." in value and os.path.isfile(os.path.join(directory, value)):
        return subdir + "/" + value
    return value


# ---- the scorecard ----


def quantity(rid):
    return rid.split(".")[-1].replace("_", " ")


class Footnotes:
    """Long reasons in the scorecard become numbered notes under it."""

    def __init__(self, limit=70):
        self.limit, self.notes = limit, []

    def cite(self, text):
        if len(text) <= self.limit:
            return text
        if text not in self.notes:
            self.notes.append(text)
        return f"[{self.notes.index(text) + 1}]"

    def lines(self):
        return [f"{i}. {note}" for i, note in enumerate(self.notes, 1)]


def integrator_verdict(ref, entry, integrator):
    """(kind, detail) of one integrator's value of one id. kind: reproduced, within (detail: the
    relative difference), differs / not (detail: the reason), fails, figure, input, missing."""
    if ref.get("value") is None and ref.get("reported", "").startswith("Fig."):
        return ("figure", ref.get("unchecked", "")) if entry is not None else ("missing", None)
    if entry is None or integrator not in entry:
        return "missing", None
    value = entry[integrator]
    if "check" in ref:
        check = ref["check"]
        target = check_target(ref)
        failures = evaluate_check(dict(check, integrators=[integrator]), entry, target)
        diff = relative_difference(value, target)
        if failures:
            if integrator not in (check.get("integrators") or SCORE_INTEGRATORS):
                return "differs", ref.get("unchecked", f"{integrator} is not checked")
            if "known_mismatch" in check:
                return "not", check["known_mismatch"]
            return "fails", None
        if check.get("at_most_paper") or diff is None or diff <= EXACT:
            return ("reproduced", None) if diff is None or diff <= EXACT else ("within", diff)
        return "within", diff
    if ref.get("value") is None:
        return "differs", ref.get("unchecked", "")
    diff = relative_difference(value, ref["value"])
    if diff is not None and diff <= 1e-9:
        return "input", None
    if diff is not None and diff <= EXACT:
        return "reproduced", None
    return "differs", ref.get("unchecked", "")


def phrase(kind, detail, notes):
    if kind == "reproduced":
        return "reproduced"
    if kind == "within":
        return f"reproduced within {100 * detail:.1f}%"
    if kind == "differs":
        return "differs, because " + notes.cite(detail)
    if kind == "not":
        return "not reproduced, because " + notes.cite(detail)
    if kind == "fails":
        return "differs: its check fails"
    if kind == "figure":
        return "drawn below; " + detail.replace("a figure: ", "")
    if kind == "input":
        return "as given"
    return "missing"


def id_verdict(ref, entry, notes):
    """The verdict of one id over the scorecard's integrators, and whether it is only an input."""
    kinds = {i: integrator_verdict(ref, entry, i) for i in SCORE_INTEGRATORS}
    present = {i: k for i, k in kinds.items() if k[0] != "missing"} or kinds
    texts = {i: phrase(*k, notes) for i, k in present.items()}
    only_input = all(k[0] == "input" for k in present.values())
    if len(set(texts.values())) == 1:
        return next(iter(texts.values())), only_input
    names = {"euler": "Euler", "cvodes_bdf": "cvodes_bdf"}
    return "; ".join(f"{names.get(i, i)} {t}" for i, t in texts.items()), only_input


def row_verdict(ids, reference, results, notes):
    """One verdict for a scorecard row from the verdicts of its ids (inputs left out)."""
    parts = [(rid, *id_verdict(reference[rid], results.get(rid), notes)) for rid in ids]
    shown = [p for p in parts if not p[2]] or parts
    if len({text for _, text, _ in shown}) == 1:
        return shown[0][1]
    groups = []  # consecutive ids with the same verdict share it
    for rid, text, _ in shown:
        if groups and groups[-1][1] == text:
            groups[-1][0].append(quantity(rid))
        else:
            groups.append(([quantity(rid)], text))
    return "; ".join(f"{', '.join(names)}: {text}" for names, text in groups)


def cell(ids, entry_of, key):
    values = []
    for rid in ids:
        entry = entry_of(rid)
        if entry is None or key not in entry:
            continue
        value = entry[key]
        shown = "figure" if is_structured(value) else fmt(value)
        values.append((quantity(rid) + " " if len(ids) > 1 else "") + shown)
    return "; ".join(values) if values else "-"


def paper_cell(ids, reference):
    out = []
    for rid in ids:
        ref = reference[rid]
        shown = ref.get("reported") if ref.get("value") is None else fmt(ref["value"])
        out.append((quantity(rid) + " " if len(ids) > 1 else "") + (shown or "-"))
    return "; ".join(out)


def scorecard(reference, results, evaluation):
    notes = Footnotes()
    lines = ["| paper artifact | paper | Euler | cvodes_bdf | verdict |", "|---|---|---|---|---|"]
    for artifact, ids in SCORECARD:
        ids = [rid for rid in ids if rid in reference]
        if not ids:
            continue
        if all(rid in evaluation["not_covered"] for rid in ids):
            lines.append(f"| {artifact} | {paper_cell(ids, reference)} | | | not run |")
            continue
        euler = cell(ids, results.get, "euler")
        cvodes = cell(ids, results.get, "cvodes_bdf")
        if ids[0].startswith("fig"):
            euler = cvodes = "see below"
        verdict = row_verdict(ids, reference, results, notes)
        lines.append(f"| {artifact} | {paper_cell(ids, reference)} | {euler} | {cvodes} | {verdict} |")
    return lines + ([""] + notes.lines() if notes.notes else [])


def beyond_the_paper(results):
    """What the project adds, with a number each where the results hold it: each study's lines
    (its notes module), then what every artifact has."""
    lines = [line for module in BEYOND_THE_PAPER for line in module.beyond_the_paper(results)]
    lines.append(
        "- **Accurate integration beside the paper's Euler** for every artifact (the columns above), "
        "and the exact gradient dJ*/dtau by the discrete adjoint (`docs/models.md` Sec. 5)."
    )
    return lines


# ---- the details ----


def flatten_rows(value, path=()):
    """A nested value as table rows: (path, {column: scalar cell}). Dicts of scalars are one row;
    deeper dicts and lists of dicts add a path component per level."""
    if isinstance(value, dict):
        scalars = {k: v for k, v in value.items() if not is_structured(v)}
        rows = [(path, scalars)] if scalars else []
        for k, v in value.items():
            if is_structured(v):
                rows += flatten_rows(v, path + (str(k),))
        return rows
    if isinstance(value, list):
        rows = []
        for i, v in enumerate(value):
            rows += flatten_rows(v, path + (str(i),)) if is_structured(v) else [(path + (str(i),), {"value": v})]
        return rows
    return [(path, {"value": value})]


def small_table(value):
    rows = flatten_rows(value)
    columns = []
    for _, cells in rows:
        columns += [c for c in cells if c not in columns]
    depth = max((len(p) for p, _ in rows), default=0)
    header = ["case"] if depth else []
    lines = ["| " + " | ".join(header + columns) + " |", "|" + "---|" * (len(header) + len(columns))]
    for path, cells in rows:
        first = [" / ".join(path)] if depth else []
        lines.append("| " + " | ".join(first + [fmt(cells[c]) if c in cells else "" for c in columns]) + " |")
    return lines


def details(manifest, reference, acceptance, results, integrators):
    lines = [
        "# Reproduction report: every id",
        "",
        "The per-id tables behind `report.md`: for each section, the ids of `paper/reference.json` "
        "(with the paper's value and the largest relative difference to it), then every extra quantity "
        "the studies report. Structured values follow each table as small tables.",
        "",
    ]
    for prefix, title, run in manifest.sections():
        ids = [rid for rid in reference if rid.split(".")[0] == prefix]
        extra = sorted(rid for rid in results if rid.split(".")[0] == prefix and rid not in reference)
        if not ids and not extra:
            continue
        in_section = {k for rid in ids + extra for k in results.get(rid, {})}
        columns = [i for i in integrators if i in in_section]
        lines += [
            f"## {title}",
            "",
            "| id | what | paper | " + " | ".join(columns) + " | other | max rel. diff | note |",
            "|" + "---|" * (6 + len(columns)),
        ]
        structured = []
        for rid in ids + extra:
            entry = results.get(rid, {})
            ref = reference.get(rid, acceptance.get(rid, {}))
            paper = reference.get(rid, {}).get("value")
            cells = []
            for i in columns:
                value = entry.get(i)
                if i not in entry:
                    cells.append("")
                elif is_structured(value):
                    cells.append("table below")
                else:
                    cells.append(fmt(value))
            diffs = [relative_difference(entry[i], paper) for i in columns if i in entry]
            diffs = [d for d in diffs if d is not None]
            others = {k: v for k, v in entry.items() if k not in META_KEYS and k not in columns}
            if any(is_structured(v) for v in list(others.values()) + [entry.get(i) for i in columns]):
                structured.append(rid)
            other = "; ".join(f"{k} {'table below' if is_structured(v) else fmt(v)}" for k, v in others.items())
            name = f"`{rid}`" if rid in reference else f"`{rid}` (extra)"
            lines.append(
                f"| {name} | {ref.get('what', '')} | {fmt(paper) if rid in reference else ''} | "
                + " | ".join(cells)
                + f" | {other} | {f'{100 * max(diffs):.2g}%' if diffs else ''} | "
                f"{fmt(entry.get('note', ''))} |"
            )
        lines.append("")
        for rid in structured:
            value = {k: v for k, v in results[rid].items() if k not in META_KEYS}
            lines += [f"**`{rid}`**", ""] + small_table(value) + [""]
    return lines


# ---- main ----


def load_json(path, what):
    with open(path) as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise study_manifest.ContractError(f"{what}: not JSON ({e})")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", required=True)
    parser.add_argument("--reference", default=os.path.join(ROOT, "paper", "reference.json"))
    parser.add_argument(
        "--acceptance",
        default=os.path.join(ROOT, "paper", "acceptance.json"),
        help="checks on quantities the paper does not report",
    )
    parser.add_argument("--manifest", default=study_manifest.MANIFEST)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument(
        "--runs",
        nargs="*",
        default=None,
        help="the runs that ran (default: every run of the manifest); ids of others are not covered",
    )
    args = parser.parse_args(argv)

    contract = []
    manifest = study_manifest.Manifest.load(args.manifest)
    reference = load_json(args.reference, "paper/reference.json")
    acceptance = load_json(args.acceptance, "paper/acceptance.json") if os.path.exists(args.acceptance) else {}
    for validate, data, what in (
        (study_manifest.validate_reference, reference, "paper/reference.json"),
        (study_manifest.validate_acceptance, acceptance, "paper/acceptance.json"),
    ):
        try:
            validate(data, what)
            manifest.check_ids(data, what)
        except study_manifest.ContractError as e:
            contract.append(str(e))
    runs = manifest.runs if args.runs is None else [manifest.run(name) for name in args.runs]
    ran = {run["name"] for run in runs}
    results, errors = merge(args.results, manifest, runs)
    contract += errors
    try:
        if results:
            study_manifest.validate_result_file(results, "results.json (merged)")
    except study_manifest.ContractError as e:
        contract.append(str(e))
    with open(os.path.join(args.results, "results.json"), "w") as f:
        json.dump(results, f, indent=2)

    evaluation = evaluate(reference, acceptance, results, manifest.owner, ran, args.quick)
    evaluation["failures"] = contract + evaluation["failures"]
    timings = {}
    timings_path = os.path.join(args.results, "timings.json")
    if os.path.exists(timings_path):
        with open(timings_path) as f:
            timings = json.load(f)

    present = {k for entry in results.values() for k in entry}
    integrators = [i for i in INTEGRATOR_ORDER if i in present]
    ok = passed(evaluation)
    status = (
        "all checks passed"
        if ok
        else f"{len(evaluation['missing'])} ids missing, {len(evaluation['failures'])} checks or contracts failed"
    )
    if evaluation["known"]:
        status += f"; {len(evaluation['known'])} documented mismatches with the paper"

    lines = [
        "# Reproduction report",
        "",
        "Nakanishi, Radulescu & Vijayakumar, *Spatio-temporal Optimization of Multi-phase Movements*, "
        "IROS 2013, rerun by `make studies` on the paper's Euler discretization and on CVODES (BDF). "
        "ASSUMED values: `paper/README.md`, `docs/models.md`. Every id: `report_details.md`.",
        "",
    ]
    if args.quick:
        lines += ["**Quick mode** (test-suite sizes): the values are not comparable with the paper.", ""]
    lines += [f"**Status: {status}.**", ""]
    lines += scorecard(reference, results, evaluation) + [""]
    lines += ["## What this project adds", ""] + beyond_the_paper(results) + [""]
    stiff = stiff_notes.which_integrator(results)
    if stiff:
        lines += ["## Which integrator to choose", ""] + stiff + [""]
    lines += sweeps_section(args.results, reference)

    problems = (
        [f"- not covered: `{m}` (its study did not run)" for m in evaluation["not_covered"]]
        + [f"- missing: `{m}`" for m in evaluation["missing"]]
        + [f"- failed: {m}" for m in evaluation["failures"]]
        + [f"- not reproduced (documented): {'; '.join(found)}" for _, _, found in evaluation["known"]]
        + [f"- a documented mismatch now passes its check: `{m}`" for m in evaluation["reproduced_now"]]
    )
    if problems:
        lines += ["## Checks", ""] + problems + [""]
    if timings:
        lines += [
            "## Run time",
            "",
            f"The whole run: {timings.get('total', 0.0):.0f} s, "
            f"{timings.get('jobs', 1)} studies at a time on "
            f"{timings.get('threads_per_study', 1)} thread(s) each ("
            + ", ".join(f"{k} {v:.0f} s" for k, v in timings.get("studies", {}).items())
            + ").",
            "",
        ]

    lines += ["## Figures", ""]
    for run in manifest.runs:
        if run["name"] not in ran:
            continue
        for figure in run["figures"]:
            png = figure["file"]
            if os.path.exists(os.path.join(args.results, png)):
                lines += [f"**{figure['caption']}** (`{png}`)", "", f"![{png}]({png})", ""]
            else:
                lines += [f"- not drawn: `{png}` ({figure['caption']})", ""]
    with open(os.path.join(args.results, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(args.results, "report_details.md"), "w") as f:
        f.write("\n".join(details(manifest, reference, acceptance, results, integrators)) + "\n")
    print(f"[report] {os.path.join(args.results, 'report.md')}: {status}")
    for m in evaluation["missing"] + evaluation["failures"]:
        print(f"[report]   {m}", file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
