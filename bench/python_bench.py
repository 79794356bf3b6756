#!/usr/bin/env python3
"""Table I solved from Python against the same solves in C++, and a model written in Python.

1. Overhead of the bindings: each case of bench/table1_bench.cc (C++ model, default options,
   step 0.01 s) timed in that C++ program and through the multiphase module, round after round
   (the machine is shared: the minimum over the rounds of each side is compared). Each round
   runs both sides in fresh processes: a sub-millisecond solve's time depends on the process's
   memory layout (one C++ process after another differed by up to 25%), so one long-lived
   Python process against a new C++ one each round would compare one layout against the best
   of many. Target: at most 10% more wall time from Python.
2. PythonDynamics: the complete fixed-time solve with Table I's oscillator written in Python
   (with its Jacobian, and without: central differences) against the C++ model, both from
   Python on one thread; the slowdown is reported.

    PYTHONPATH=build/python python3 bench/python_bench.py --cxx-bench build/bench/table1_bench
"""
import argparse
import copy
import json
import re
import subprocess
import sys
import time

import numpy as np

import multiphase as mp


def table1(step=0.01):
    return mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=step))


def complete_fixed(integrator, threads, step=0.01):
    solver = mp.HybridIlqr(mp.make_integrator(integrator), num_threads=threads)
    problem = table1(step)
    return lambda: solver.solve(problem)


def individual_fixed(integrator, threads):
    solver = mp.HybridIlqr(mp.make_integrator(integrator), num_threads=threads)
    problem = table1()
    return lambda: mp.solve_individually(problem, solver)


def complete_time_optimization(integrator, threads):
    optimizer = mp.TemporalOptimizer(mp.make_integrator(integrator), inner=mp.IlqrOptions(num_threads=threads))
    problem = table1()
    return lambda: optimizer.solve(problem)


# name in table1_bench.cc (its argument: the linearization threads) -> (the same solve from
# Python, rounds: the time optimization takes seconds per solve)
CASES = {
    "BM_CompleteFixed/euler/1": (lambda: complete_fixed("euler", 1), None),
    "BM_CompleteFixed/euler/2": (lambda: complete_fixed("euler", 2), None),
    "BM_CompleteFixed/cvodes_bdf/1": (lambda: complete_fixed("cvodes_bdf", 1), None),
    "BM_CompleteFixed/cvodes_bdf/2": (lambda: complete_fixed("cvodes_bdf", 2), None),
    "BM_IndividualFixed/euler/1": (lambda: individual_fixed("euler", 1), None),
    "BM_IndividualFixed/euler/2": (lambda: individual_fixed("euler", 2), None),
    "BM_CompleteTimeOptimization/cvodes_bdf/1": (lambda: complete_time_optimization("cvodes_bdf", 1), 3),
    "BM_CompleteTimeOptimization/cvodes_bdf/2": (lambda: complete_time_optimization("cvodes_bdf", 2), 3),
}
# Not Table I: one step per phase, so that the difference is the bindings' cost per solve.
PER_CALL = "BM_CompleteFixed/euler_one_step_per_phase/1"
PER_CALL_SOLVE = lambda: complete_fixed("euler", 1, 1.0)  # noqa: E731


def seconds_per_call(run, min_time):
    """(wall, calling thread's CPU) time of run(), the means over as many calls as fill
    min_time (after one warm-up call)."""
    run()
    calls, started, cpu = 0, time.perf_counter(), time.thread_time()
    while True:
        run()
        calls += 1
        elapsed = time.perf_counter() - started
        if elapsed >= min_time:
            return elapsed / calls, (time.thread_time() - cpu) / calls


def python_seconds(name, min_time):
    """(wall, calling thread's CPU) time per solve of a case, in a new Python process."""
    out = subprocess.run(
        [sys.executable, __file__, "--one-case", name, "--min-time", str(min_time)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return tuple(json.loads(out))


def cxx_seconds(binary, name, min_time):
    """(wall, benchmark thread's CPU) time per solve in table1_bench."""
    out = subprocess.run(
        [
            binary,
            f"--benchmark_filter=^{name}(/real_time)?$",
            f"--benchmark_min_time={min_time}",
            "--benchmark_format=json",
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    (record,) = json.loads(out)["benchmarks"]
    assert record["time_unit"] == "ms"
    return record["real_time"] / 1e3, record["cpu_time"] / 1e3


def python_oscillator(k, with_jacobian):
    def f(x, u):
        return np.array([x[1], -k * x[0] + u[0]])

    def jacobian(x, u):
        return np.array([[0.0, 1.0], [-k, 0.0]]), np.array([[0.0], [1.0]])

    return mp.PythonDynamics(f, 2, 1, jacobian if with_jacobian else None)


def with_python_model(with_jacobian):
    problem = table1()
    system = copy.copy(problem.system)  # the system is shared: change a copy
    for mode in system.modes:
        mode.dynamics = python_oscillator(mode.dynamics.stiffness, with_jacobian)
    problem.system = system
    return problem


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cxx-bench", help="the table1_bench program (required)")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--min-time", type=float, default=0.2, help="seconds per measurement")
    parser.add_argument(
        "--cases",
        default="",
        help="only the cases whose names match this "
        "regular expression (the overhead part; the PythonDynamics part always runs)",
    )
    parser.add_argument("--one-case", help=argparse.SUPPRESS)  # the child of python_seconds
    args = parser.parse_args()
    if args.one_case:
        make = CASES[args.one_case][0] if args.one_case in CASES else PER_CALL_SOLVE
        print(json.dumps(seconds_per_call(make(), args.min_time)))
        return
    if not args.cxx_bench:
        parser.error("--cxx-bench is required")

    # Wall time is what the target is about; on a shared machine it is noisy, so the calling
    # thread's CPU time is shown beside it: on one thread it is the whole solve's work, less
    # disturbed by other processes (on two it depends on how the work was shared out).
    print(
        "Table I from Python against C++ (C++ model, step 0.01 s, default options but the "
        "threads: the case's last number; minimum over up to "
        f"{args.rounds} interleaved rounds of >= {args.min_time} s each)"
    )
    print(
        f"{'case':42s} {'wall: C++':>10s} {'Python':>8s} {'overhead':>9s}   "
        f"{'CPU: C++':>9s} {'Python':>8s} {'overhead':>9s}  [ms]"
    )
    worst_wall = worst_cpu = 0.0
    for name, (_, rounds) in CASES.items():
        if not re.search(args.cases, name):
            continue
        cxx, py = [], []
        for _ in range(min(args.rounds, rounds or args.rounds)):  # interleaved, so that a busy
            cxx.append(cxx_seconds(args.cxx_bench, name, args.min_time))  # spell hits both sides
            py.append(python_seconds(name, args.min_time))
        wall = [min(t[0] for t in side) for side in (cxx, py)]
        cpu = [min(t[1] for t in side) for side in (cxx, py)]
        worst_wall = max(worst_wall, wall[1] / wall[0] - 1)
        if name.endswith("/1"):
            worst_cpu = max(worst_cpu, cpu[1] / cpu[0] - 1)
        print(
            f"{name:42s} {1e3 * wall[0]:10.3f} {1e3 * wall[1]:8.3f} "
            f"{100 * (wall[1] / wall[0] - 1):8.1f}%   {1e3 * cpu[0]:9.3f} {1e3 * cpu[1]:8.3f} "
            f"{100 * (cpu[1] / cpu[0] - 1):8.1f}%"
        )
    print(
        f"largest overhead: wall {100 * worst_wall:.1f}%, CPU on one thread "
        f"{100 * worst_cpu:.1f}% (target "
        f"<= 10%: {'met' if worst_wall <= 0.10 else 'NOT met'} in wall time, "
        f"{'met' if worst_cpu <= 0.10 else 'NOT met'} in CPU time)"
    )
    cxx = min(cxx_seconds(args.cxx_bench, PER_CALL, args.min_time)[0] for _ in range(args.rounds))
    py = min(python_seconds(PER_CALL, args.min_time)[0] for _ in range(args.rounds))
    print(
        f"cost of a call from Python: {1e6 * (py - cxx):.1f} us per solve ({PER_CALL}: "
        f"{1e6 * cxx:.1f} us in C++, {1e6 * py:.1f} us from Python)\n"
    )

    # One thread on both sides (a Python model runs on one anyway): the models' own cost.
    print("PythonDynamics against the C++ model (complete fixed-time solve from Python, one " "thread)")
    print(f"{'integrator':12s} {'model':34s} {'[ms]':>10s} {'slowdown':>9s}")
    for integrator in ("euler", "cvodes_bdf"):
        solver = mp.HybridIlqr(mp.make_integrator(integrator), num_threads=1)
        models = [
            ("C++ (LinearOscillator)", table1()),
            ("Python, with its Jacobian", with_python_model(True)),
            ("Python, central differences", with_python_model(False)),
        ]
        reference = None
        for label, problem in models:
            summary, solution = solver.solve(problem)
            assert summary.termination == mp.IlqrTermination.CONVERGENCE, summary.brief_report()
            seconds = min(
                seconds_per_call(lambda: solver.solve(problem), args.min_time)[0]
                for _ in range(max(1, args.rounds // 2))
            )
            reference = reference or seconds
            print(f"{integrator:12s} {label:34s} {1e3 * seconds:10.3f} " f"{seconds / reference:8.1f}x")


if __name__ == "__main__":
    main()
