"""Table I, row (4): the stationary point of the discretized complete problem.

(a) the smallest eigenvalue of the Hessian of J*(tau) at the stationary point against the steps
per phase N, beside a 1/N line; (b) J* along the flat direction ("lengthen phase 1") at the
study's step.

Usage: table1_stationary.py <table1_stationary.csv> <output.png>
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)


def main(csv_path, png_path):
    eig_n, eig = [], []
    along_s, along_J = [], []
    with open(csv_path) as f:
        for row in csv.DictReader(f):
            if row["kind"] == "eigenvalue":
                eig_n.append(int(row["steps_per_phase"]))
                eig.append(float(row["smallest_eigenvalue"]))
            else:
                along_s.append(float(row["s"]))
                along_J.append(float(row["J"]))
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.loglog(eig_n, eig, "o-", color="tab:blue", label="smallest eigenvalue of d2J*/dtau2")
    if eig_n:
        a.loglog(eig_n, [eig[0] * eig_n[0] / n for n in eig_n], "--", color="0.5", label="1/N")
    a.set_xlabel("steps per phase N")
    a.set_ylabel("eigenvalue")
    a.set_title("(a) the flat direction flattens with N")
    a.legend(fontsize=8)
    b.plot(along_s, along_J, "o-", color="tab:red")
    b.set_xlabel("s: tau* + s v (v: flat direction, unit length) [s]")
    b.set_ylabel("J*")
    b.set_title("(b) J* along the flat direction")
    b.ticklabel_format(useOffset=False)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)


if __name__ == "__main__":
    main(*sys.argv[1:3])
