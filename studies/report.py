"""Writes paper/generated/results.json and report.md from the studies' result files.

For every id of paper/reference.json: the paper's value, each integrator's value side by side,
the relative difference, and a line of explanation (the study's "note", or one derived here);
the figures embedded. Exits non-zero if an id is missing or a value leaves the tolerance that
reference.json documents for it ("check"). With --quick (the test suite's small sizes) only the
presence of every id is checked.

Usage: report.py --results <dir> --reference <reference.json> [--quick]
"""
import argparse
import glob
import json
import math
import os
import sys

SECTIONS = [
    ("table1", "Table I: linear switching system (Sec. IV-A)"),
    ("fig2", "Fig. 2: linear switching system trajectories"),
    ("brach", "Brachiation with a MACCEPA actuator (Sec. IV-B)"),
    ("fig4", "Fig. 4: brachiation movement and joint trajectories"),
    ("fig5", "Fig. 5: brachiation cumulative running cost"),
    ("hop", "Hopper with variable-stiffness hip and leg (Sec. IV-C)"),
    ("fig7", "Fig. 7: hopper under pushes"),
    ("hopsens_qtf100", "Hopper, sensitivity: the ASSUMED periodicity weight Q_Tf times 100 (cvodes_bdf)"),
    ("conv", "Convergence and accuracy studies"),
]
META_KEYS = {"paper", "note"}
# Figures of a section that live outside its prefix (a variant's own folder).
SECTION_FIGURES = {"hopsens_qtf100": ["sensitivity/fig7_hopper.png", "sensitivity/fig7_hopper_strip.png"]}


def merge(results_dir):
    merged = {}
    for path in sorted(glob.glob(os.path.join(results_dir, "*.json")) +
                       glob.glob(os.path.join(results_dir, "*", "*.json"))):
        name = os.path.basename(path)
        if name in ("results.json", "timings.json"):
            continue
        with open(path) as f:
            for key, value in json.load(f).items():
                merged.setdefault(key, {}).update(value)
    return merged


def fmt(value):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        if isinstance(value, int) or float(value).is_integer() and abs(value) < 1e6:
            return str(int(value)) if isinstance(value, int) else f"{value:.4g}"
        return f"{value:.4g}"
    if isinstance(value, list):
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return "(" + ", ".join(f"{v:.4g}" for v in value) + ")"
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k} {fmt(v)}" for k, v in value.items())
    return str(value).replace("|", "/")


def numbers(value):
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, (int, float)):
        return [float(value)]
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return [float(v) for v in value]
    return None


def relative_difference(ours, paper):
    a, b = numbers(ours), numbers(paper)
    if a is None or b is None or len(a) != len(b):
        return None
    return max(abs(x - y) / max(abs(y), 1e-12) for x, y in zip(a, b))


def evaluate_check(check, entry, paper):
    """Returns a list of failure messages (empty: passed)."""
    failures = []
    integrators = check.get("integrators") or [k for k in entry if k not in META_KEYS]
    for integrator in integrators:
        if integrator not in entry:
            failures.append(f"no value for {integrator}")
            continue
        ours = entry[integrator]
        if "relative" in check:
            diff = relative_difference(ours, paper)
            if diff is None or diff > check["relative"]:
                failures.append(f"{integrator} {fmt(ours)} differs from the paper's {fmt(paper)} by "
                                f"{'?' if diff is None else f'{100 * diff:.2f}%'} > {100 * check['relative']:.2f}%")
        if check.get("at_most_paper") and numbers(ours) and numbers(paper):
            slack = check.get("slack", 0.0)
            if numbers(ours)[0] > numbers(paper)[0] * (1 + slack):
                failures.append(f"{integrator} {fmt(ours)} is above the paper's {fmt(paper)}")
        if "at_most" in check and (numbers(ours) is None or max(numbers(ours)) > check["at_most"]):
            failures.append(f"{integrator} {fmt(ours)} is above {check['at_most']}")
        if "at_least" in check and (numbers(ours) is None or min(numbers(ours)) < check["at_least"]):
            failures.append(f"{integrator} {fmt(ours)} is below {check['at_least']}")
        if "equals" in check and ours != check["equals"]:
            failures.append(f"{integrator} {fmt(ours)} is not {fmt(check['equals'])}")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", required=True)
    parser.add_argument("--reference", required=True)
    parser.add_argument("--acceptance", default=None,
                        help="checks on quantities the paper does not report (acceptance.json)")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--studies", nargs="*", default=None,
                        help="the studies that were run; ids of other studies are reported as not covered")
    args = parser.parse_args()
    with open(args.reference) as f:
        reference = json.load(f)
    results = merge(args.results)
    with open(os.path.join(args.results, "results.json"), "w") as f:
        json.dump(results, f, indent=2)

    run = set(args.studies) if args.studies is not None else {ref.get("study") for ref in reference.values()}
    not_covered = [rid for rid, ref in reference.items() if ref.get("study") not in run]
    missing = [rid for rid in reference if rid not in results and rid not in not_covered]
    failures = []
    known, reproduced_now = [], []  # documented mismatches with the paper, and ones that now pass
    acceptance = {}
    if args.acceptance and os.path.exists(args.acceptance):
        with open(args.acceptance) as f:
            acceptance = json.load(f)
    if not args.quick:
        for rid, ref in list(reference.items()) + list(acceptance.items()):
            if "check" not in ref or ref.get("study") not in run:
                continue
            if rid not in results:
                failures.append(f"{rid}: missing")
                continue
            target = ref["check"].get("relative_to", ref.get("value"))
            found = [f"{rid}: {m}" for m in evaluate_check(ref["check"], results[rid], target)]
            if "known_mismatch" in ref["check"]:
                (known if found else reproduced_now).extend(
                    [f"{m} ({ref['check']['known_mismatch']})" for m in found] or [rid])
            else:
                failures += found

    timings = {}
    timings_path = os.path.join(args.results, "timings.json")
    if os.path.exists(timings_path):
        with open(timings_path) as f:
            timings = json.load(f)

    present = {k for entry in results.values() for k in entry}
    integrators = [i for i in ("euler", "rk4", "cvodes_bdf", "cvodes_adams") if i in present]
    lines = ["# Reproduction report", "",
             "Nakanishi, Radulescu & Vijayakumar, *Spatio-temporal Optimization of Multi-phase Movements*, "
             "IROS 2013, rerun by `make studies`. For each id of `paper/reference.json`: the paper's value, "
             "the Euler baseline and the accurate integrators side by side, the largest relative difference "
             "to the paper, and why they differ. ASSUMED values are listed in `paper/README.md`.", ""]
    if args.quick:
        lines += ["**Quick mode** (test-suite sizes): values are not comparable with the paper.", ""]
    if timings:
        total = timings.get("total", 0.0)
        lines += [f"Wall time of the whole run: {total:.0f} s (" +
                  ", ".join(f"{k} {v:.0f} s" for k, v in timings.get("studies", {}).items()) + ").", ""]
    status = "all checks passed" if not (missing or failures) else f"{len(missing)} ids missing, {len(failures)} checks failed"
    if known:
        status += f"; {len(known)} documented mismatches with the paper"
    lines += [f"**Status: {status}.**", ""]
    for m in not_covered:
        lines.append(f"- not covered: `{m}` (its study, {reference[m].get('study')}, is not part of this run)")
    for m in missing:
        lines.append(f"- missing: `{m}`")
    for m in failures:
        lines.append(f"- check failed: {m}")
    for m in known:
        lines.append(f"- **not reproduced** (documented): {m}")
    for m in reproduced_now:
        lines.append(f"- a documented mismatch now passes its check: `{m}`")
    if missing or failures or not_covered or known or reproduced_now:
        lines.append("")

    for prefix, title in SECTIONS:
        ids = [rid for rid in reference if rid.split(".")[0] == prefix]
        extra = sorted(rid for rid in results if rid.split(".")[0] == prefix and rid not in reference)
        if not ids and not extra:
            continue
        in_section = {k for rid in ids + extra for k in results.get(rid, {})}
        columns = [i for i in integrators if i in in_section]
        lines += [f"## {title}", "",
                  "| id | what | paper | " + " | ".join(columns) + " | max rel. diff | explanation |",
                  "|" + "---|" * (5 + len(columns))]
        for rid in ids + extra:
            entry = results.get(rid, {})
            ref = reference.get(rid, {})
            paper = ref.get("value") if rid in reference else None
            cells = [fmt(entry.get(i)) if i in entry else "" for i in columns]
            diffs = [relative_difference(entry[i], paper) for i in columns if i in entry]
            diffs = [d for d in diffs if d is not None]
            diff = f"{100 * max(diffs):.1f}%" if diffs else ""
            note = entry.get("note", "")
            others = "; ".join(f"{k}: {fmt(v)}" for k, v in entry.items()
                               if k not in META_KEYS and k not in integrators)
            if others and others not in note:
                note = (note + "; " if note else "") + (others if len(others) < 300 else others[:300] + " ...")
            what = ref.get("what", "")
            name = f"`{rid}`" if rid in reference else f"`{rid}` (extra)"
            lines.append(f"| {name} | {what} | {fmt(paper)} | " + " | ".join(cells) + f" | {diff} | {note} |")
        lines.append("")
        figures = sorted(os.path.basename(p) for p in glob.glob(os.path.join(args.results, prefix + "*.png")))
        figures += [f for f in SECTION_FIGURES.get(prefix, []) if os.path.exists(os.path.join(args.results, f))]
        for png in figures:
            lines += [f"![{png}]({png})", ""]
    with open(os.path.join(args.results, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"[report] {os.path.join(args.results, 'report.md')}: {status}")
    return 1 if (missing or failures) else 0


if __name__ == "__main__":
    sys.exit(main())
