"""The report's section on the uncertainty sweeps over the ASSUMED values (studies/sweep.py):
each sweep's summary.json (a fresh `make sweep`'s, else the one committed under paper/sweeps,
else make studies' small one), its model's lines (studies/sweep_models/) and its figures."""
import json
import os

import sweep_models
from report_format import short

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER_SWEEPS = os.path.join(ROOT, "paper", "sweeps")


def _read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def load_sweep_summaries(results_dir, name):
    """(full, small): the full sweep's summary (a fresh `make sweep`'s in results_dir/sweeps, else
    the one committed under paper/sweeps, with the commit it was computed at) and make studies'
    small one; None where absent."""
    full = _read_json(os.path.join(results_dir, "sweeps", name, "summary.json")) or _read_json(
        os.path.join(PAPER_SWEEPS, name, "summary.json")
    )
    small = _read_json(os.path.join(results_dir, "sweeps", name + "_small", "summary.json"))
    return full, small


def current_definition_hash(name):
    """The hash of studies/sweeps/<name>.json as sweep.py computes it for the full sweep."""
    import sweep

    with open(os.path.join(HERE, "sweeps", name + ".json")) as f:
        return sweep.definition_hash(sweep.effective(json.load(f)))


def _sweep_head(s, small):
    t = s.get("wall_time_per_sample", {})
    head = (
        f"**{s['name']}**: {s['ok']} of {s['samples']} samples completed, {s['failed']} failed"
        + (f", {s['missing']} not run" if s.get("missing") else "")
        + (f"; {t['median']:.1f} s median wall time per sample" if t.get("n") else "")
        + "."
    )
    if small:
        head += (
            " **Small sweep of `make studies`** (reduced steps, iterations and run lengths: "
            "the plumbing, not the answer; `make sweep` runs the full one)."
        )
    return head


def sweep_definitions():
    directory = os.path.join(HERE, "sweeps")
    if not os.path.isdir(directory):
        return []
    return sorted(f[:-5] for f in os.listdir(directory) if f.endswith(".json"))


def sweeps_section(results_dir, reference):
    """The answers of the uncertainty sweeps over the ASSUMED values, from their summary.json,
    beside the paper's values (reference.json)."""

    def value(rid):  # None where the reference lacks it (a reduced reference, as in the tests)
        return reference.get(rid, {}).get("value")

    lines = [
        "## Uncertainty sweeps over the ASSUMED values",
        "",
        "The paper does not publish its hopper parameters, hopper weights or brachiation weights; "
        "ours are ASSUMED (`docs/models.md`). `make sweep` (studies/sweep.py, on Dask) reruns the "
        "per-sample studies over them (definitions: `studies/sweeps/*.json`). Fractions: k/n = "
        "fraction [95% Wilson interval], over the samples that completed.",
        "",
    ]
    for name in sweep_definitions():
        full, small_summary = load_sweep_summaries(results_dir, name)
        s, small = (full, False) if full else (small_summary, True)
        if s is None:
            lines += [f"**{name}: not run.** `make sweep` runs it (`make studies` runs a small one).", ""]
            continue
        lines += [_sweep_head(s, small), ""]
        if full:
            computed = full.get("computed_at")
            if computed:
                lines += [
                    f"- computed at commit `{computed.get('commit', '?')[:12]}` on {computed.get('date', '?')} "
                    f"(`paper/sweeps/{name}/summary.json`; {computed.get('how', '')})"
                ]
            current = current_definition_hash(name)
            if full.get("definition_hash") != current:
                lines += [
                    f"- **the definition has changed since** (hash `{full.get('definition_hash')}`, now "
                    f"`{current}`): these fractions answer the old one; rerun `make sweep`"
                ]
            else:
                lines += [f"- definition unchanged since (hash `{current}`)"]
            if small_summary:
                lines += [
                    "- plumbing check, make studies' small sweep: "
                    + _sweep_head(small_summary, False).replace("**", "")
                ]
            lines += [""]
        model = sweep_models.MODELS.get(s["model"])
        if model is not None:
            lines += model.report_lines(s, value)
        if s.get("failures"):
            lines += [
                "- failed samples: " + "; ".join(f"{f['index']}: {short(f['error'], 100)}" for f in s["failures"][:5]),
                "",
            ]
        sub = s["name"]
        for png, caption in (
            (f"{sub}_hist.png", "histograms"),
            (f"{sub}_scatter.png", "each varied value against the outcome"),
        ):
            # A fresh make sweep's figures beside report.md, else the committed ones.
            for directory, link in (
                (os.path.join(results_dir, "sweeps", sub), f"sweeps/{sub}/{png}"),
                (os.path.join(PAPER_SWEEPS, sub), f"../sweeps/{sub}/{png}"),
            ):
                if os.path.exists(os.path.join(directory, png)):
                    lines += [f"**{sub}: {caption}** (`{link}`)", "", f"![{png}]({link})", ""]
                    break
    return lines
