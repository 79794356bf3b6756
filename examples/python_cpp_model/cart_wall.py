#!/usr/bin/env python3
"""The cart hitting a spring wall (k = 1000 N/m), its model written four ways, from Python.

- "compiled": the C++ functor of cart_wall.h, compiled into the extension module cart_model
  (this directory's CMakeLists.txt) and handed to multiphase as a Dynamics;
- "linear": multiphase.LinearDynamics(A, B, c), the model as matrices (C++, exact Jacobians);
- "python": multiphase.PythonDynamics with its Jacobian;
- "python_fd": multiphase.PythonDynamics without one (central differences).

Without options it checks that the four give the same solve (the ctest test); --cxx PATH also
compares with the C++ program cart_wall_timing. --time measures the solve on euler, rk4 and
cvodes_bdf for each, against the C++ program if given, and prints a Markdown table.

    PYTHONPATH=build/python:build-cart python3 examples/python_cpp_model/cart_wall.py \\
        --cxx build-cart/cart_wall_timing --time
"""
import argparse
import json
import subprocess
import sys
import time

import numpy as np

import multiphase as mp

STIFFNESS, WALL = 1000.0, 1.0


def python_model(stiffness, jacobian):
    def f(x, u):
        return np.array([x[1], u[0] - stiffness * (x[0] - WALL)])

    def df(x, u):
        return np.array([[0.0, 1.0], [-stiffness, 0.0]]), np.array([[0.0], [1.0]])

    return mp.PythonDynamics(f, 2, 1, jacobian=df if jacobian else None)


def make_dynamics(kind, stiffness):
    if kind == "compiled":
        import cart_model  # built by this directory's CMakeLists.txt

        return cart_model.CartOnSpringWall(stiffness=stiffness, wall=WALL)
    if kind == "linear":
        return mp.LinearDynamics(
            np.array([[0.0, 1.0], [-stiffness, 0.0]]), np.array([[0.0], [1.0]]), np.array([0.0, stiffness * WALL])
        )
    if kind in ("python", "python_fd"):
        return python_model(stiffness, jacobian=kind == "python")
    raise ValueError(f"unknown model kind {kind!r}")


def make_problem(kind):
    """The problem of cart_wall.h's MakeCartWallProblem, with the modes' models of `kind`."""
    system = mp.HybridSystem()
    system.add_mode("free", make_dynamics(kind, 0.0))
    system.add_mode("wall", make_dynamics(kind, STIFFNESS))
    wall = mp.AffineGuard(np.array([1.0, 0.0]), -WALL)
    system.add_transition(mp.Transition(from_mode=0, to_mode=1, guard=wall, direction=mp.CrossingDirection.RISING))
    system.add_transition(mp.Transition(from_mode=1, to_mode=0, guard=wall, direction=mp.CrossingDirection.FALLING))
    effort = mp.QuadraticRunningCost(np.zeros((2, 2)), np.zeros(2), 0.01 * np.eye(1), np.zeros(1))
    bounds = dict(control_lower=np.array([-20.0]), control_upper=np.array([20.0]))
    phases = [
        mp.Phase(mode=mode, running_cost=effort, steps=steps, duration=duration, time_cost_weight=0.1, **bounds)
        for mode, steps, duration in ((0, 60, 0.6), (1, 20, 0.1), (0, 70, 0.7))
    ]
    at_wall = mp.QuadraticPointCost(np.diag([1e3, 0.0]), np.array([WALL, 0.0]))
    return mp.HybridProblem(
        system=system,
        initial_state=np.zeros(2),
        phases=phases,
        switches=[mp.Switch(transition=k, via_cost=at_wall) for k in range(2)],
        terminal_cost=mp.QuadraticPointCost(1e3 * np.eye(2), np.zeros(2)),
    )


def solve(kind, integrator, how):
    """(seconds, J) of one solve on one thread, as the C++ program's."""
    problem = make_problem(kind)
    inner = mp.IlqrOptions(num_threads=1)
    start = time.perf_counter()
    if how == "fixed":
        summary, solution = mp.HybridIlqr(mp.make_integrator(integrator), inner).solve(problem)
        cost = solution.cost()
    else:
        summary, solution = mp.TemporalOptimizer(mp.make_integrator(integrator), inner=inner).solve(problem)
        cost = solution.solution.cost()
    elapsed = time.perf_counter() - start
    if not summary.is_solution_usable():
        raise RuntimeError(f"{kind} on {integrator}: {summary.brief_report()}")
    return elapsed, cost


def cxx(program, integrators, how, repeat):
    out = subprocess.run(
        [program, "--solve", how, "--repeat", str(repeat), *integrators], check=True, capture_output=True, text=True
    ).stdout
    return {r["integrator"]: (r["seconds"], r["cost"]) for r in map(json.loads, out.splitlines())}


def check(program):
    """The four models give the same J (and the C++ program's), and the compiled one is a
    multiphase.Dynamics."""
    import cart_model

    assert isinstance(cart_model.CartOnSpringWall(), mp.Dynamics)
    reference = {integrator: solve("compiled", integrator, "fixed")[1] for integrator in ("rk4", "cvodes_bdf")}
    for integrator, expected in reference.items():
        for kind, tolerance in (("linear", 1e-12), ("python", 1e-12), ("python_fd", 1e-6)):
            if integrator == "cvodes_bdf":
                tolerance = max(tolerance, 1e-7)  # its own error control, another Jacobian
            cost = solve(kind, integrator, "fixed")[1]
            assert abs(cost - expected) <= tolerance * abs(expected), (kind, integrator, cost, expected)
        if program:
            cost = cxx(program, [integrator], "fixed", 1)[integrator][1]
            assert abs(cost - expected) <= 1e-12 * abs(expected), ("C++", integrator, cost, expected)
    print(
        "same J from the compiled functor, LinearDynamics, PythonDynamics"
        + (" and the C++ program" if program else "")
        + ":",
        reference,
    )


def timings(program, how, repeat, integrators):
    rows = []
    if program:
        rows.append(("the model in C++ (cart_wall_timing)", cxx(program, integrators, how, repeat)))
    for kind, label in (
        ("compiled", "compiled functor from Python (cart_model)"),
        ("linear", "LinearDynamics from Python"),
        ("python", "PythonDynamics, with its Jacobian"),
        ("python_fd", "PythonDynamics, central differences"),
    ):
        row = {}
        for integrator in integrators:
            runs = [solve(kind, integrator, how) for _ in range(repeat)]
            row[integrator] = (min(r[0] for r in runs), runs[0][1])
        rows.append((label, row))
    base = rows[0][1]
    print("| model | " + " | ".join(integrators) + " |")
    print("|---|" + "---|" * len(integrators))
    for label, row in rows:
        cells = [f"{row[i][0]:.3g} s ({row[i][0] / base[i][0]:.2f}x)" for i in integrators]
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("J:", {label: {i: row[i][1] for i in integrators} for label, row in rows}, file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cxx", help="the C++ program cart_wall_timing, to compare with")
    parser.add_argument("--time", action="store_true", help="measure instead of checking")
    parser.add_argument(
        "--solve",
        choices=("timeopt", "fixed"),
        default="timeopt",
        help="what --time measures (default: the time optimization)",
    )
    parser.add_argument("--repeat", type=int, default=3, help="solves per cell (the fastest)")
    parser.add_argument("--integrators", default="euler,rk4,cvodes_bdf", help="what --time measures, comma-separated")
    args = parser.parse_args()
    if args.time:
        timings(args.cxx, args.solve, args.repeat, args.integrators.split(","))
    else:
        check(args.cxx)


if __name__ == "__main__":
    main()
