"""Reruns every study of the paper (make studies): each study program in order, with progress
and timing, then merges the result files into results.json and writes report.md.

Usage: run_studies.py --bin <dir of the study programs> --out <paper/generated>
                      --reference <paper/reference.json> --studies <name> [<name> ...]
"""
import argparse
import json
import os
import subprocess
import sys
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--reference", required=True)
    parser.add_argument("--studies", nargs="+", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    timings = {}
    start = time.time()
    for i, study in enumerate(args.studies, 1):
        print(f"[studies] ({i}/{len(args.studies)}) {study} ...", flush=True)
        t0 = time.time()
        result = subprocess.run([os.path.join(args.bin, study), "--out", os.path.join(args.out, study + ".json")])
        timings[study] = time.time() - t0
        if result.returncode != 0:
            print(f"[studies] {study} FAILED (exit {result.returncode}) after {timings[study]:.1f} s", file=sys.stderr)
            return 1
        print(f"[studies] {study} done in {timings[study]:.1f} s", flush=True)
    # Variants: a study rerun with one ASSUMED value changed, into its own folder and ids.
    variants = [("hopper", "sensitivity/hopper_qtf100.json",
                 ["--integrator", "cvodes_bdf", "--no-gain-scan", "--terminal-weight-scale", "100",
                  "--result-prefix", "hopsens_qtf100"])]
    for study, out, extra in variants:
        if study not in args.studies:
            continue
        path = os.path.join(args.out, out)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        print(f"[studies] variant {study} {' '.join(extra)} ...", flush=True)
        t0 = time.time()
        result = subprocess.run([os.path.join(args.bin, study), "--out", path, *extra])
        timings[f"{study} variant"] = time.time() - t0
        if result.returncode != 0:
            print(f"[studies] variant of {study} FAILED (exit {result.returncode})", file=sys.stderr)
            return 1
        print(f"[studies] variant done in {timings[study + ' variant']:.1f} s", flush=True)
    with open(os.path.join(args.out, "timings.json"), "w") as f:
        json.dump({"studies": timings, "total": time.time() - start}, f, indent=2)

    report = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "report.py"),
                             "--results", args.out, "--reference", args.reference,
                             "--acceptance", os.path.join(os.path.dirname(args.reference), "acceptance.json"),
                             "--studies", *args.studies])
    print(f"[studies] all studies in {time.time() - start:.1f} s; results in {args.out}", flush=True)
    return report.returncode


if __name__ == "__main__":
    sys.exit(main())
