"""The checks of the report (studies/report.py): how a result entry is compared with the paper's
value or a target (the "check" objects of paper/reference.json and paper/acceptance.json), and
whether a run passes."""
from report_format import META_KEYS, fmt, is_number


def numbers(value):
    if is_number(value):
        return [float(value)]
    if isinstance(value, list) and value and all(is_number(v) for v in value):
        return [float(v) for v in value]
    return None


def relative_difference(ours, paper):
    """The largest elementwise relative difference, or None if the values do not compare."""
    a, b = numbers(ours), numbers(paper)
    if a is None or b is None or len(a) != len(b):
        return None
    return max(abs(x - y) / max(abs(y), 1e-12) for x, y in zip(a, b))


# ---- the check rules ----


def evaluate_check(check, entry, paper):
    """The failure messages of one check on one result entry (empty: passed).

    check: the "check" object of reference.json or acceptance.json; entry: the result entry
    {integrator: value, ...}; paper: the value to compare with (the paper's, or relative_to).
    """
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
                failures.append(
                    f"{integrator} {fmt(ours)} differs from the paper's {fmt(paper)} by "
                    f"{'?' if diff is None else f'{100 * diff:.2f}%'} > {100 * check['relative']:.2f}%"
                )
        if check.get("at_most_paper"):
            a, b = numbers(ours), numbers(paper)
            if a is None or b is None or a[0] > b[0] * (1 + check.get("slack", 0.0)):
                failures.append(f"{integrator} {fmt(ours)} is above the paper's {fmt(paper)}")
        if "at_most" in check and (numbers(ours) is None or max(numbers(ours)) > check["at_most"]):
            failures.append(f"{integrator} {fmt(ours)} is above {check['at_most']}")
        if "at_least" in check and (numbers(ours) is None or min(numbers(ours)) < check["at_least"]):
            failures.append(f"{integrator} {fmt(ours)} is below {check['at_least']}")
        if "equals" in check and ours != check["equals"]:
            failures.append(f"{integrator} {fmt(ours)} is not {fmt(check['equals'])}")
    return failures


def check_target(ref):
    return ref["check"].get("relative_to", ref.get("value"))


def evaluate(reference, acceptance, results, owner, ran, quick=False):
    """Decides whether the run passes.

    owner(id) -> the run owning the id; ran: the names of the runs that ran. Returns a dict:
    not_covered (ids whose study did not run), missing (ids absent from the results), failures
    (messages), known (documented mismatches, with their reasons), reproduced_now (documented
    mismatches that now pass), outcome (id -> "pass" / "fail" / "known" / "missing").
    """
    out = {"not_covered": [], "missing": [], "failures": [], "known": [], "reproduced_now": [], "outcome": {}}
    for rid in reference:
        if owner(rid) not in ran:
            out["not_covered"].append(rid)
        elif rid not in results:
            out["missing"].append(rid)
            out["outcome"][rid] = "missing"
    if quick:
        return out
    for rid, ref in list(reference.items()) + list(acceptance.items()):
        if "check" not in ref or owner(rid) not in ran:
            continue
        if rid not in results:
            if rid not in out["missing"]:
                out["failures"].append(f"{rid}: missing")
            out["outcome"][rid] = "missing"
            continue
        found = [f"{rid}: {m}" for m in evaluate_check(ref["check"], results[rid], check_target(ref))]
        if "known_mismatch" in ref["check"]:
            if found:
                out["known"].append((rid, ref["check"]["known_mismatch"], found))
                out["outcome"][rid] = "known"
            else:
                out["reproduced_now"].append(rid)
                out["outcome"][rid] = "pass"
        else:
            out["failures"] += found
            out["outcome"][rid] = "fail" if found else "pass"
    return out


def passed(evaluation):
    return not (evaluation["missing"] or evaluation["failures"])
