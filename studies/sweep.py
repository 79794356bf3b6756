"""Uncertainty sweeps over the ASSUMED values (the paper did not publish its hopper parameters,
hopper weights or brachiation weights; docs/models.md), run on Dask.

A sweep is a JSON definition (studies/sweeps/<name>.json): the model, the values it varies
and how (uniform within +-x% of the default, or log-uniform within x/ and *factor), the number
of samples, the integrator, the model's options and the quantities each sample records
(studies/sweep_models/). Each sample is one Dask task with its own seed,
SeedSequence(seed).spawn: sample i's values depend only on the definition and i.

Results survive interruption: each finished sample is written at once, atomically, to
<out>/<name>/samples-<hash>/<i>.json, where <hash> is that of the definition without its sample
count (a changed definition starts a new directory; more samples extend the old one). A rerun
skips the samples already done and retries the failed ones. A sample that raises, or whose
worker dies, is recorded with its message; the sweep goes on. Then <out>/<name>/summary.json
(the fractions with 95% Wilson intervals, the distributions) and the figures.

Usage:
  sweep.py [names or definition files ...]  (default: every studies/sweeps/*.json)
           [--samples N] [--small] [--scheduler tcp://HOST:PORT] [--workers N]
           [--out paper/generated/sweeps] [--python-path build/python]

By default an embedded LocalCluster runs the samples, one single-threaded worker process per
core. --scheduler sends them to a running cluster instead, whose workers must import
multiphase and sweep_models: start them with PYTHONPATH=<build>/python:<repo>/studies.
--small: the definition's "small" overrides (make studies' sizes), into <out>/<name>_small/.
"""
import argparse
import copy
import hashlib
import json
import math
import os
import sys
import tempfile
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DEFINITIONS = os.path.join(HERE, "sweeps")
DEFAULT_OUT = os.path.join(ROOT, "paper", "generated", "sweeps")
DEFAULT_PYTHON_PATH = os.path.join(ROOT, "build", "python")
sys.path.insert(0, HERE)
from sweep_statistics import distribution  # noqa: E402

DISTRIBUTIONS = {"uniform_relative": "relative", "log_uniform": "factor"}
TOP_FIELDS = {
    "name": str,
    "about": str,
    "model": str,
    "samples": int,
    "seed": int,
    "integrator": str,
    "vary": list,
    "options": dict,
    "record": list,
    "small": dict,
    "summary": dict,
}
REQUIRED = ("name", "model", "samples", "seed", "integrator", "vary", "record")


def model_of(definition):
    """The definition's model (a sweep_models.Model)."""
    import sweep_models

    return sweep_models.MODELS[definition["model"]]


class DefinitionError(ValueError):
    pass


def _type_name(t):
    return {
        str: "a string",
        int: "an integer",
        float: "a number",
        list: "a list",
        dict: "an object",
        bool: "true or false",
    }.get(t, t.__name__)


def _fail(source, field, expected, actual):
    raise DefinitionError(f"{source}: {field}: expected {expected}, got {json.dumps(actual)}")


def _check_type(source, field, value, t):
    ok = isinstance(value, t) and not (t in (int, float) and isinstance(value, bool))
    if t is float and isinstance(value, int) and not isinstance(value, bool):
        ok = True
    if not ok:
        _fail(source, field, _type_name(t), value)


def validate(definition, source="definition"):
    """Checks a definition (a dict); raises DefinitionError naming the field, what was
    expected and what it holds. Returns the model (sweep_models.Model)."""
    import sweep_models

    if not isinstance(definition, dict):
        _fail(source, "(top level)", "an object", definition)
    for key in definition:
        if key not in TOP_FIELDS:
            _fail(source, key, "one of the fields " + ", ".join(sorted(TOP_FIELDS)), key)
    for key in REQUIRED:
        if key not in definition:
            raise DefinitionError(f"{source}: {key}: expected a value, got nothing (required field)")
    for key, t in TOP_FIELDS.items():
        if key in definition:
            _check_type(source, key, definition[key], t)
    if not definition["name"].replace("_", "").isalnum():
        _fail(source, "name", "letters, digits and _", definition["name"])
    model = sweep_models.MODELS.get(definition["model"])
    if model is None:
        _fail(source, "model", "one of " + ", ".join(sorted(sweep_models.MODELS)), definition["model"])
    if definition["samples"] < 1:
        _fail(source, "samples", "at least 1", definition["samples"])
    if definition["integrator"] not in model.integrators:
        _fail(source, "integrator", "one of " + ", ".join(model.integrators), definition["integrator"])
    names = set()
    for i, v in enumerate(definition["vary"]):
        where = f"vary[{i}]"
        _check_type(source, where, v, dict)
        if v.get("name") not in model.varied:
            _fail(
                source,
                where + ".name",
                f"a value of the {definition['model']} model: " + ", ".join(model.varied),
                v.get("name"),
            )
        if v["name"] in names:
            _fail(source, where + ".name", "a value not varied twice", v["name"])
        names.add(v["name"])
        if v.get("distribution") not in DISTRIBUTIONS:
            _fail(source, where + ".distribution", "one of " + ", ".join(DISTRIBUTIONS), v.get("distribution"))
        width = DISTRIBUTIONS[v["distribution"]]
        allowed = {"name", "distribution", width}
        for key in v:
            if key not in allowed:
                _fail(source, f"{where}.{key}", "one of the fields " + ", ".join(sorted(allowed)), key)
        if width not in v:
            raise DefinitionError(f"{source}: {where}.{width}: expected a number, got nothing")
        _check_type(source, f"{where}.{width}", v[width], float)
        if width == "relative" and not 0 <= v[width] < 1:
            _fail(source, f"{where}.relative", "a fraction in [0, 1)", v[width])
        if width == "factor" and not v[width] >= 1:
            _fail(source, f"{where}.factor", "a number >= 1", v[width])
    # A value of the model the definition does not vary is held at its default.
    options = definition.get("options", {})
    for key, value in options.items():
        if key not in model.options:
            _fail(
                source,
                f"options.{key}",
                f"an option of the {definition['model']} model: " + ", ".join(model.options),
                key,
            )
        default = model.options[key]
        t = type(default)
        _check_type(source, f"options.{key}", value, float if t is float else t)
        if t in (int, float) and not value > 0 and key not in model.nonnegative_options:
            _fail(source, f"options.{key}", "a number > 0", value)
    for key in model.subset_options:
        for choice in options.get(key, []):
            if choice not in model.options[key]:
                _fail(source, f"options.{key}", "a list of " + ", ".join(model.options[key]), options[key])
    if not definition["record"]:
        _fail(source, "record", "a non-empty list of quantities", definition["record"])
    for i, q in enumerate(definition["record"]):
        if q not in model.quantities:
            _fail(
                source,
                f"record[{i}]",
                f"a quantity of the {definition['model']} model: " + ", ".join(model.quantities),
                q,
            )
    small = definition.get("small", {})
    for key in small:
        if key not in ("samples", "options"):
            _fail(source, f"small.{key}", "one of the fields samples, options", key)
    if small:
        validate(effective(definition, small=True), source + " (small)")
    return model


def effective(definition, small=False, samples=None):
    """The definition that runs: with the "small" overrides (and _small in its name) if asked,
    and the sample count given on the command line."""
    d = copy.deepcopy(definition)
    overrides = d.pop("small", {})
    if small:
        d["name"] += "_small"
        d["samples"] = overrides.get("samples", d["samples"])
        d["options"] = {**d.get("options", {}), **overrides.get("options", {})}
    if samples is not None:
        d["samples"] = samples
    return d


def definition_hash(definition):
    """The hash of what decides every sample's values and results (all but the sample count and
    the description)."""
    keyed = {k: v for k, v in definition.items() if k not in ("samples", "about", "summary")}
    text = json.dumps(keyed, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def load(name_or_path):
    path = name_or_path if name_or_path.endswith(".json") else os.path.join(DEFINITIONS, name_or_path + ".json")
    if not os.path.exists(path):
        raise DefinitionError(f"{name_or_path}: no such sweep (expected {path})")
    with open(path) as f:
        try:
            definition = json.load(f)
        except json.JSONDecodeError as e:
            raise DefinitionError(f"{path}: not JSON ({e})")
    validate(definition, os.path.relpath(path, ROOT) if path.startswith(ROOT) else path)
    return definition


# ---- the samples ----


def sample_values(definition, model, index):
    """Sample `index`'s seed, factors (the multiplier on each default) and values."""
    import numpy as np

    sequence = np.random.SeedSequence(definition["seed"], spawn_key=(index,))
    rng = np.random.default_rng(sequence)
    factors, values = {}, {}
    for name in model.varied:  # every value, the varied ones drawn in the definition's order
        factors[name] = 1.0
    for v in definition["vary"]:
        if v["distribution"] == "uniform_relative":
            factors[v["name"]] = float(1.0 + rng.uniform(-v["relative"], v["relative"]))
        else:
            factors[v["name"]] = float(math.exp(rng.uniform(-math.log(v["factor"]), math.log(v["factor"]))))
    for name, varied in model.varied.items():
        default = varied.default()
        f = factors[name]
        values[name] = [float(x) * f for x in default] if isinstance(default, list) else float(default) * f
    return int(sequence.generate_state(1)[0]), factors, values


def write_atomically(path, data):
    directory = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def sample_path(samples_dir, index):
    return os.path.join(samples_dir, f"{index:05d}.json")


def read_sample(samples_dir, index):
    try:
        with open(sample_path(samples_dir, index)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


class Progress:
    def __init__(self, name, total, done, failed):
        self.name, self.total = name, total
        self.done, self.failed = done, failed
        self.start, self.new, self.last = time.time(), 0, 0.0
        self.printed = None

    def update(self, ok, final=False):
        if ok is not None:
            self.new += 1
            if ok:
                self.done += 1
            else:
                self.failed += 1
        now = time.time()
        if final and self.printed == (self.done, self.failed):
            return
        if not final and now - self.last < 1.0 and self.done + self.failed < self.total:
            return
        self.printed = (self.done, self.failed)
        self.last = now
        elapsed = now - self.start
        rate = self.new / elapsed if elapsed > 0 else 0.0
        remaining = self.total - self.done - self.failed
        eta = f", about {remaining / rate / 60:.1f} min left" if rate > 0 and remaining else ""
        print(
            f"[sweep {self.name}] {self.done} done, {self.failed} failed, {remaining} remaining, "
            f"{rate * 60:.1f} samples/min{eta}",
            file=sys.stderr,
            flush=True,
        )


def run(definition, client, out):
    """Runs the samples not yet done; returns the summary (also written to summary.json)."""
    import distributed
    import sweep_models

    model = model_of(definition)
    name, n = definition["name"], definition["samples"]
    digest = definition_hash(definition)
    sweep_dir = os.path.join(out, name)
    samples_dir = os.path.join(sweep_dir, f"samples-{digest}")
    os.makedirs(samples_dir, exist_ok=True)
    write_atomically(
        os.path.join(samples_dir, "definition.json"), {k: v for k, v in definition.items() if k != "samples"}
    )
    options = {**model.options, **definition.get("options", {}), "integrator": definition["integrator"]}
    todo, done = [], 0
    for i in range(n):
        s = read_sample(samples_dir, i)
        if s is not None and s.get("status") == "ok":
            done += 1
        else:
            todo.append(i)
    print(
        f"[sweep {name}] {n} samples ({done} done before, {len(todo)} to run) in "
        f"{os.path.relpath(samples_dir, ROOT) if samples_dir.startswith(ROOT) else samples_dir}",
        file=sys.stderr,
        flush=True,
    )
    progress = Progress(name, n, done, 0)
    start = time.time()
    futures = {}
    inputs = {}
    for i in todo:
        seed, factors, values = sample_values(definition, model, i)
        inputs[i] = (seed, factors, values)
        f = client.submit(
            sweep_models.run_sample,
            definition["model"],
            options,
            values,
            i,
            seed,
            definition["record"],
            key=f"{name}-{digest}-{i}",
            pure=False,
        )
        futures[f] = i
    for future in distributed.as_completed(list(futures)):
        i = futures[future]
        seed, factors, values = inputs[i]
        record = {"index": i, "seed": seed, "factors": factors, "values": values, "definition_hash": digest}
        try:
            answer = future.result()
            record.update(status="ok", **answer)
        except Exception as e:  # the sample raised, or its worker died: recorded, never fatal
            tb = getattr(e, "__traceback__", None)
            record.update(
                status="failed",
                error=f"{type(e).__name__}: {e}",
                traceback="".join(traceback.format_exception(type(e), e, tb))[-4000:],
            )
        write_atomically(sample_path(samples_dir, i), record)
        future.release()
        progress.update(record["status"] == "ok")
    progress.update(None, final=True)
    summary = summarize(definition, samples_dir, time.time() - start, len(todo))
    write_atomically(os.path.join(sweep_dir, "summary.json"), summary)
    try:
        figures(summary, definition, samples_dir, sweep_dir)
    except Exception as e:  # a figure is not the answer: say so, keep the summary
        print(f"[sweep {name}] figures not drawn: {e}", file=sys.stderr)
    return summary


# ---- the summary ----


def load_samples(samples_dir, n):
    samples = [read_sample(samples_dir, i) for i in range(n)]
    return [s for s in samples if s is not None]


def summarize(definition, samples_dir, wall_time, ran):
    samples = load_samples(samples_dir, definition["samples"])
    ok = [s for s in samples if s["status"] == "ok"]
    failed = [s for s in samples if s["status"] == "failed"]
    times = [s["wall_time"] for s in ok if "wall_time" in s]
    outcomes, distributions, extra = model_of(definition).summarize(definition, [s["result"] for s in ok])
    summary = {
        "name": definition["name"],
        "model": definition["model"],
        "definition_hash": definition_hash(definition),
        "definition": definition,
        "samples": definition["samples"],
        "ok": len(ok),
        "failed": len(failed),
        "missing": definition["samples"] - len(samples),
        "failures": [{"index": s["index"], "error": s["error"]} for s in failed][:20],
        "wall_time_per_sample": distribution(times),
        "this_run": {"samples_run": ran, "wall_time": wall_time},
        "outcomes": outcomes,
        "distributions": distributions,
        **extra,
    }
    return summary


# ---- the figures ----


def figures(summary, definition, samples_dir, sweep_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = model_of(definition)
    samples = [s for s in load_samples(samples_dir, definition["samples"]) if s["status"] == "ok"]
    hists = model.histograms(definition)
    if not samples or not hists:
        return []
    name = definition["name"]
    outcome = model.scatter_outcome(definition)
    written = []

    def save(fig, suffix):
        fig.tight_layout()
        path = os.path.join(sweep_dir, f"{name}_{suffix}.png")
        fig.savefig(path, dpi=100)
        plt.close(fig)
        written.append(path)

    fig, axes = plt.subplots(1, len(hists), figsize=(4 * len(hists), 3.2), squeeze=False)
    for ax, (_, label, get) in zip(axes[0], hists):
        ax.hist([get(s) for s in samples], bins=min(30, max(5, len(samples) // 4)), color="0.4")
        ax.set_xlabel(label)
        ax.set_ylabel("samples")
    model.mark_histogram(axes[0][0], summary)
    fig.suptitle(f"{name}: {len(samples)} samples")
    save(fig, "hist")

    varied = definition["vary"]
    fig, axes = plt.subplots(1, len(varied), figsize=(3 * len(varied), 3), squeeze=False, sharey=True)
    green, legend = model.scatter_colour(definition)
    colour = ["tab:green" if green(s) else "tab:red" for s in samples]
    for ax, v in zip(axes[0], varied):
        ax.scatter([s["factors"][v["name"]] for s in samples], [outcome[2](s) for s in samples], s=10, c=colour)
        if v["distribution"] == "log_uniform":
            ax.set_xscale("log")
        ax.set_xlabel(f"{v['name']} / default")
    axes[0][0].set_ylabel(outcome[1])
    fig.suptitle(f"{name}: each varied value against the outcome ({legend})")
    save(fig, "scatter")
    return written


# ---- main ----


def make_client(args, python_path):
    import distributed

    if args.scheduler:
        return distributed.Client(args.scheduler, timeout=args.connect_timeout), None
    workers = args.workers or os.cpu_count() or 1
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return distributed.Client(cluster), cluster


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweeps", nargs="*", help="names in studies/sweeps/ or definition files")
    parser.add_argument("--samples", type=int, default=None, help="override the definition's count")
    parser.add_argument("--small", action="store_true", help="the definitions' small sizes (make studies)")
    parser.add_argument("--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:PORT")
    parser.add_argument(
        "--workers", type=int, default=None, help="workers of the embedded LocalCluster (default: the cores)"
    )
    parser.add_argument("--connect-timeout", default="30s")
    parser.add_argument("--out", default=DEFAULT_OUT)
    parser.add_argument(
        "--python-path",
        default=os.environ.get("MULTIPHASE_PYTHON_PATH", DEFAULT_PYTHON_PATH),
        help="the directory holding the multiphase module (default: build/python)",
    )
    args = parser.parse_args(argv)
    if args.samples is not None and args.samples < 1:
        parser.error(f"--samples: expected at least 1, got {args.samples}")
    if args.workers is not None and args.workers < 1:
        parser.error(f"--workers: expected at least 1, got {args.workers}")
    names = args.sweeps or sorted(f for f in os.listdir(DEFINITIONS) if f.endswith(".json"))
    names = [os.path.join(DEFINITIONS, n) if n.endswith(".json") and not os.path.exists(n) else n for n in names]
    # The workers of the LocalCluster inherit this environment: the module, this directory, and
    # one thread for any numerical library underneath.
    python_path = os.path.abspath(args.python_path)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [python_path, HERE] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    )
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.path[:0] = [python_path]
    try:
        definitions = [effective(load(n), small=args.small, samples=args.samples) for n in names]
    except DefinitionError as e:
        print(f"[sweep] invalid definition: {e}", file=sys.stderr)
        return 2
    client, cluster = make_client(args, python_path)
    try:
        where = args.scheduler or f"a LocalCluster of {len(client.scheduler_info()['workers'])} workers"
        print(f"[sweep] running {', '.join(d['name'] for d in definitions)} on {where}", file=sys.stderr)
        for definition in definitions:
            s = run(definition, client, args.out)
            t = s["wall_time_per_sample"]
            per = f"{t['median']:.2f} s median per sample" if t.get("n") else "no sample done"
            print(
                f"[sweep {s['name']}] {s['ok']} ok, {s['failed']} failed of {s['samples']}; {per}; "
                f"summary: {os.path.join(args.out, s['name'], 'summary.json')}",
                file=sys.stderr,
            )
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
