"""Reruns every study of the paper (make studies): the runs of studies/manifest.json, up to
--jobs at a time (a run starts once the runs it needs have finished), with each run's output
prefixed by its name and kept in <out>/logs/<run>.log; then report.py merges the result files
into results.json and writes report.md.

The studies are independent programs, and a study's linearization gains only about 1.3x from
a second thread on this 2-core machine, so two studies side by side on one thread each finish
sooner than one after the other on two; the results do not depend on the thread count. The
longest runs start first: their durations are read from the last timings.json, if any, else
from the manifest's measured "seconds".

Then the small uncertainty sweeps (studies/sweep.py --small: 8 samples of each definition of
studies/sweeps/ at reduced sizes, into <out>/sweeps/<name>_small/) on a LocalCluster, unless
--no-sweeps or the Python module is not built; `make sweep` runs the full ones.

Usage: run_studies.py --bin <dir of the study programs> --out <paper/generated>
                      [--runs <name> ...]   (default: every run of the manifest)
                      [--jobs N]            (default: the number of cores, at most 2)
                      [--python-path DIR]   (the multiphase module; default <bin>/../python)
                      [--no-sweeps]
                      [--full]              (also the full_only runs: make studies-full)
"""
import argparse
import json
import os
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import manifest as study_manifest  # noqa: E402


def previous_durations(out):
    try:
        with open(os.path.join(out, "timings.json")) as f:
            return json.load(f).get("studies", {})
    except (OSError, ValueError):
        return {}


class Run:
    """One study program running, its output copied line by line to the console and its log."""

    def __init__(self, run, command, log_path):
        self.name = run["name"]
        self.log_path = log_path
        self.start = time.time()
        self.log = open(log_path, "w", buffering=1)  # line-buffered: `tail -f` follows it
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.reader = threading.Thread(target=self._copy, daemon=True)
        self.reader.start()

    def _copy(self):
        for line in self.process.stdout:
            self.log.write(line)
            # A study's progress lines name it already.
            sys.stdout.write(line if line.startswith(f"[{self.name}]") else f"[{self.name}] {line}")
            sys.stdout.flush()

    def poll(self):
        code = self.process.poll()
        if code is not None:
            self.reader.join()
            self.log.close()
        return code


def run_small_sweeps(args, here, timings):
    """make studies' small sweeps; a failure to run them is reported, not fatal (the report
    then says the sweeps did not run)."""
    python_path = args.python_path or os.path.join(os.path.dirname(os.path.abspath(args.bin)), "python")
    if not os.path.isdir(python_path) or not any(f.startswith("multiphase.") for f in os.listdir(python_path)):
        print(f"[studies] small sweeps skipped: no multiphase module in {python_path}", flush=True)
        return
    start = time.time()
    print("[studies] small uncertainty sweeps (studies/sweep.py --small)", flush=True)
    code = subprocess.run(
        [
            sys.executable,
            os.path.join(here, "sweep.py"),
            "--small",
            "--python-path",
            python_path,
            "--out",
            os.path.join(args.out, "sweeps"),
        ]
    ).returncode
    timings["sweeps_small"] = time.time() - start
    print(
        f"[studies] small sweeps {'done' if code == 0 else f'FAILED (exit {code})'} in {time.time() - start:.1f} s",
        flush=True,
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--runs", nargs="+", default=None, help="a subset of the manifest's runs")
    parser.add_argument(
        "--jobs",
        type=int,
        default=min(2, os.cpu_count() or 1),
        help="studies run side by side (default: the cores, at most 2)",
    )
    parser.add_argument(
        "--python-path", default=None, help="the directory of the multiphase module (default: <bin>/../python)"
    )
    parser.add_argument("--no-sweeps", action="store_true", help="skip the small uncertainty sweeps")
    parser.add_argument("--full", action="store_true", help="also the runs marked full_only (make studies-full)")
    args = parser.parse_args()
    if args.jobs < 1:
        parser.error(f"--jobs: expected at least 1, got {args.jobs}")
    manifest = study_manifest.Manifest.load()
    if args.runs is None:
        runs = [run for run in manifest.runs if args.full or not run["full_only"]]
        for run in manifest.runs:
            if run not in runs:
                print(
                    f"[studies] {run['name']} is left to make studies-full (its ids are not covered here)",
                    flush=True,
                )
    else:
        runs = [manifest.run(name) for name in args.runs]
    os.makedirs(os.path.join(args.out, "logs"), exist_ok=True)
    # Threads per study: the cores shared among the studies running at once.
    threads = max(1, (os.cpu_count() or 1) // args.jobs)
    last = previous_durations(args.out)
    selected = {run["name"] for run in runs}
    # Longest first: by the last run's durations, else by the manifest's measured "seconds"
    # (on a fresh clone the manifest's order would leave hopper_qtf100, the longest, alone at
    # the end: 344 s measured against about 270 s longest first); unknown ones first.
    waiting = sorted(runs, key=lambda r: -last.get(r["name"], r.get("seconds", float("inf"))))
    running, done, timings = [], set(), {}
    start = time.time()
    failed = None
    while (waiting or running) and failed is None:
        ready = [r for r in waiting if all(n in done or n not in selected for n in r["needs"])]
        while ready and len(running) < args.jobs:
            run = ready.pop(0)
            waiting.remove(run)
            out = os.path.join(args.out, run["out"])
            os.makedirs(os.path.dirname(out), exist_ok=True)
            command = [os.path.join(args.bin, run["program"]), *run["args"], "--threads", str(threads), "--out", out]
            print(
                f"[studies] ({len(done) + len(running) + 1}/{len(runs)}) {run['name']} "
                f"{' '.join(run['args'])} (log: logs/{run['name']}.log)",
                flush=True,
            )
            running.append(Run(run, command, os.path.join(args.out, "logs", run["name"] + ".log")))
        time.sleep(0.2)
        for r in list(running):
            code = r.poll()
            if code is None:
                continue
            running.remove(r)
            timings[r.name] = time.time() - r.start
            if code != 0:
                failed = r
                print(
                    f"[studies] {r.name} FAILED (exit {code}) after {timings[r.name]:.1f} s; "
                    f"its output: {r.log_path}",
                    file=sys.stderr,
                )
            else:
                done.add(r.name)
                print(f"[studies] {r.name} done in {timings[r.name]:.1f} s", flush=True)
    if failed is not None:
        for r in running:  # the others' results would not be reported
            r.process.terminate()
            r.process.wait()
        return 1
    if not args.no_sweeps and args.runs is None:  # --full or not
        run_small_sweeps(args, os.path.dirname(os.path.abspath(__file__)), timings)
    with open(os.path.join(args.out, "timings.json"), "w") as f:
        json.dump(
            {"studies": timings, "total": time.time() - start, "jobs": args.jobs, "threads_per_study": threads},
            f,
            indent=2,
        )

    here = os.path.dirname(os.path.abspath(__file__))
    report = subprocess.run(
        [
            sys.executable,
            os.path.join(here, "report.py"),
            "--results",
            args.out,
            "--runs",
            *[run["name"] for run in runs],
        ]
    )
    print(
        f"[studies] all studies in {time.time() - start:.1f} s ({args.jobs} at a time); results in {args.out}",
        flush=True,
    )
    return report.returncode


if __name__ == "__main__":
    sys.exit(main())
