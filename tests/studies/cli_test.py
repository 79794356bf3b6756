#!/usr/bin/env python3
"""The study programs' command lines on bad input: each case must end with exit code 2 and a
message naming the option, before any work (so within seconds) and without touching the result
file. Also: a result file that cannot be written (--out /dev/full) is a non-zero exit with a
message, and a stray word after the options is an error.

Usage: cli_test.py <bin dir> <scratch dir>
"""
import json
import os
import shutil
import subprocess
import sys


def main():
    bin_dir, scratch = sys.argv[1], sys.argv[2]
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    failures = []

    def run(study, args, timeout=60):
        cmd = [os.path.join(bin_dir, study)] + args
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stderr, " ".join(cmd)

    def expect(study, args, rc, message, keep=None):
        out = os.path.join(scratch, study + ".json")
        if keep is not None:
            with open(out, "w") as f:
                f.write(keep)
        code, err, cmd = run(study, args + ["--out", out] if "--out" not in args else args)
        if code != rc or message not in err:
            failures.append(
                f"{cmd}\n  exit {code} (expected {rc}); stderr:\n  {err.strip()}\n" f"  expected the message: {message}"
            )
        if keep is not None:
            with open(out) as f:
                if f.read() != keep:
                    failures.append(f"{cmd}: overwrote {out}")

    good = '{"previous": "results"}\n'
    # Names are matched whole, not as substrings; an unknown one is an error (it used to write
    # an empty convergence.json over the good one and exit 0).
    expect(
        "convergence",
        ["--problems", "nope"],
        2,
        "--problems: unknown problem 'nope'; known: linear, brachiation, hopper",
        keep=good,
    )
    expect("convergence", ["--problems", "linea"], 2, "unknown problem 'linea'", keep=good)
    # A stray positional word was ignored.
    expect("table1_linear", ["--quick", "extra"], 2, "too many positional options", keep=good)
    # An explicit --times-from that does not exist was silently replaced by a recomputation.
    expect(
        "fig2_linear",
        ["--times-from", os.path.join(scratch, "nonexistent.json")],
        2,
        "--times-from '" + os.path.join(scratch, "nonexistent.json") + "': no such file",
        keep=good,
    )
    # --min-duration was ignored by the default gradient descent, and with lbfgs checked only
    # after the Euler run.
    expect(
        "brachiation",
        ["--min-duration", "0.1"],
        2,
        "--min-duration = 0.1: applies only to --temporal-method lbfgs",
        keep=good,
    )
    expect(
        "brachiation",
        ["--temporal-method", "lbfgs", "--min-duration", "-1"],
        2,
        "--min-duration = -1: must be > 0 and finite",
        keep=good,
    )
    # Tolerances CVODES cannot meet: rc 139 (brachiation) and a false CONVERGENCE (table1).
    expect(
        "brachiation",
        ["--quick", "--integrator", "cvodes_bdf", "--rtol", "1e-300", "--atol", "1e-300"],
        2,
        "rtol = 1e-300: must be in [1e-15, 1)",
        keep=good,
    )
    expect(
        "table1_linear",
        ["--integrator", "cvodes_bdf", "--rtol", "1e-300", "--atol", "1e-300"],
        2,
        "rtol = 1e-300: must be in [1e-15, 1)",
        keep=good,
    )
    # A result file that cannot be written: it exited 0 and printed "written:".
    # (table1_linear writes nothing beside its JSON, so nothing lands in /dev.)
    code, err, cmd = run(
        "table1_linear", ["--quick", "--integrator", "euler", "--no-plots", "--out", "/dev/full"], timeout=300
    )
    if code == 0 or "writing /dev/full failed: No space left on device" not in err:
        failures.append(f"{cmd}\n  exit {code}; stderr:\n  {err.strip()}")

    # --no-plots: the result file names no figure that was never drawn.
    out = os.path.join(scratch, "fig2_linear.json")
    code, err, cmd = run("fig2_linear", ["--quick", "--integrator", "euler", "--no-plots", "--out", out], timeout=300)
    if code != 0:
        failures.append(f"{cmd}\n  exit {code}; stderr:\n  {err.strip()}")
    else:
        with open(out) as f:
            entry = json.load(f)["fig2.linear"]
        if "figure" in entry or "data" not in entry:
            failures.append(f"{cmd}: fig2.linear = {entry} (expected data and no figure)")

    # brachiation drew its plots before writing its JSON: a plot failure (here: the figure's
    # path is a directory) lost every result. It must be reported and leave the results.
    brach = os.path.join(scratch, "brach")
    os.makedirs(os.path.join(brach, "fig5_brachiation.png"))
    out = os.path.join(brach, "brachiation.json")
    code, err, cmd = run(
        "brachiation", ["--quick", "--integrator", "euler", "--threads", "1", "--out", out], timeout=300
    )
    if code == 0 or "plot script failed" not in err:
        failures.append(f"{cmd}\n  exit {code} (expected non-zero); stderr:\n  {err.strip()}")
    elif not os.path.exists(out) or "brach.ind_fixed.J" not in json.load(open(out)):
        failures.append(f"{cmd}: a plot failure left no results in {out}")
    elif not os.path.exists(os.path.join(brach, "brachiation_trajectories.csv")):
        failures.append(f"{cmd}: a plot failure left no CSV")

    for f in failures:
        print("FAILED:", f)
    print(f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
