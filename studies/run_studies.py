"""Reruns every study of the paper (make studies): each run of studies/manifest.json in order,
with progress and timing, then report.py merges the result files into results.json and writes
report.md.

Usage: run_studies.py --bin <dir of the study programs> --out <paper/generated>
                      [--runs <name> ...]   (default: every run of the manifest)
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import manifest as study_manifest  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--runs", nargs="+", default=None, help="a subset of the manifest's runs")
    args = parser.parse_args()
    manifest = study_manifest.Manifest.load()
    runs = manifest.runs if args.runs is None else [manifest.run(name) for name in args.runs]
    os.makedirs(args.out, exist_ok=True)

    timings = {}
    start = time.time()
    for i, run in enumerate(runs, 1):
        name = run["name"]
        command = [os.path.join(args.bin, run["program"]), *run["args"], "--out", os.path.join(args.out, run["out"])]
        print(f"[studies] ({i}/{len(runs)}) {name} {' '.join(run['args'])}...", flush=True)
        os.makedirs(os.path.dirname(command[-1]), exist_ok=True)
        t0 = time.time()
        result = subprocess.run(command)
        timings[name] = time.time() - t0
        if result.returncode != 0:
            print(f"[studies] {name} FAILED (exit {result.returncode}) after {timings[name]:.1f} s", file=sys.stderr)
            return 1
        print(f"[studies] {name} done in {timings[name]:.1f} s", flush=True)
    with open(os.path.join(args.out, "timings.json"), "w") as f:
        json.dump({"studies": timings, "total": time.time() - start}, f, indent=2)

    here = os.path.dirname(os.path.abspath(__file__))
    report = subprocess.run([sys.executable, os.path.join(here, "report.py"), "--results", args.out,
                             "--runs", *[run["name"] for run in runs]])
    print(f"[studies] all studies in {time.time() - start:.1f} s; results in {args.out}", flush=True)
    return report.returncode


if __name__ == "__main__":
    sys.exit(main())
