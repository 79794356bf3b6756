"""LinearDynamics(A, B, c): the C++ affine model, against the C++ functor model it equals, and
its input checks."""
import numpy as np
import pytest

import multiphase as mp


def oscillator(k):
    return mp.LinearDynamics(np.array([[0.0, 1.0], [-k, 0.0]]), np.array([[0.0], [1.0]]), np.zeros(2))


def test_evaluate_is_exact():
    A = np.array([[0.1, 1.0, -2.0], [0.5, -0.3, 0.0], [4.0, 2.0, -1.0]])
    B = np.array([[1.0, 0.0], [0.0, 2.0], [-1.0, 3.0]])
    c = np.array([0.5, -1.0, 2.0])
    d = mp.LinearDynamics(A, B, c)
    assert isinstance(d, mp.Dynamics) and (d.state_size, d.control_size) == (3, 2)
    x, u = np.array([0.3, -0.7, 1.1]), np.array([-0.4, 0.9])
    f, fx, fu = d.evaluate(x, u)
    assert np.allclose(f, A @ x + B @ u + c, rtol=0, atol=1e-15)
    assert np.array_equal(fx, A) and np.array_equal(fu, B)
    assert np.array_equal(d.A, A) and np.array_equal(d.B, B) and np.array_equal(d.c, c)


def test_solves_as_the_cpp_functor_model():
    """Table I's problem with its oscillators as matrices: the same J as with LinearOscillator."""
    reference = mp.make_linear_switching_problem()
    problem = mp.make_linear_switching_problem()
    system = mp.HybridSystem(
        modes=[mp.Mode(name=m.name, dynamics=oscillator(m.dynamics.stiffness)) for m in reference.system.modes],
        transitions=list(reference.system.transitions),
    )
    problem.system = system
    for name in ("euler", "rk4", "cvodes_bdf"):
        solver = mp.HybridIlqr(mp.make_integrator(name))
        expected = solver.solve(reference)[1].cost()
        cost = solver.solve(problem)[1].cost()
        tolerance = 1e-12 if name != "cvodes_bdf" else 1e-9
        assert cost == pytest.approx(expected, rel=tolerance), name


def test_a_mode_without_controls():
    drift = mp.LinearDynamics(np.eye(2), np.zeros((2, 0)), np.array([0.0, -9.81]))
    assert drift.control_size == 0
    f, _, fu = drift.evaluate(np.array([1.0, 2.0]), np.zeros(0))
    assert np.allclose(f, [1.0, 2.0 - 9.81]) and fu.shape == (2, 0)


@pytest.mark.parametrize(
    "args, message",
    [
        ((np.zeros((2, 3)), np.zeros((2, 1)), np.zeros(2)), "LinearDynamics: A has size 2x3: expected 2x2"),
        ((np.eye(2), np.zeros((3, 1)), np.zeros(2)), "LinearDynamics: B has size 3x1: expected 2x1"),
        ((np.eye(2), np.zeros((2, 1)), np.zeros(3)), "LinearDynamics: c has size 3: expected 2"),
        (
            (np.eye(2), np.array([[0.0, 0.0], [0.0, np.nan]]), np.zeros(2)),
            r"LinearDynamics: B\[1,1\] = .*must be finite",
        ),
        ((np.eye(2), np.zeros((2, 1)), np.array([np.inf, 0.0])), r"LinearDynamics: c\[0\] = .*must be finite"),
    ],
)
def test_bad_inputs_are_named(args, message):
    with pytest.raises(ValueError, match=message):
        mp.LinearDynamics(*args)
