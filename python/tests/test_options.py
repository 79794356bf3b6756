"""Options as keyword arguments, validated by the C++ IsValid: ValueError with its message."""
import pytest

import multiphase as mp

# (Options class, a field, a value its IsValid rejects)
BAD = [
    (mp.IlqrOptions, "max_iterations", 0),
    (mp.IlqrOptions, "step_size_factor", 1.5),
    (mp.IlqrOptions, "num_threads", 0),
    (mp.TemporalOptions, "learning_rate", -1.0),
    (mp.TemporalOptions, "initial_step_limit", 2.0),
    (mp.IntegratorOptions, "rtol", 1e-17),
    (mp.IntegratorOptions, "atol", 0.0),
    (mp.IntegratorOptions, "substeps", 0),
    (mp.EventSimulatorOptions, "control_interval", 0.0),
]


@pytest.mark.parametrize("options,field,value", BAD)
def test_a_bad_option_is_a_value_error_with_the_cpp_message(options, field, value):
    o = options()
    assert o.is_valid() == (True, "")
    setattr(o, field, value)  # plain assignment is not checked; IsValid says why it is bad
    ok, message = o.is_valid()
    assert not ok and message.startswith(field)
    with pytest.raises(ValueError) as error:
        options(**{field: value})
    assert str(error.value) == message


def test_the_solvers_check_their_options_as_in_cpp():
    o = mp.IlqrOptions()
    o.max_iterations = 0
    message = o.is_valid()[1]
    euler = mp.make_integrator("euler")
    with pytest.raises(ValueError) as error:
        mp.HybridIlqr(euler, o)  # the C++ constructor's own message
    assert str(error.value) == "iLQR options: " + message
    with pytest.raises(ValueError) as error:
        mp.HybridIlqr(euler, max_iterations=0)
    assert str(error.value) == "iLQR options: " + message
    t = mp.TemporalOptions()
    t.inner.max_iterations = 0  # nested options refer to the struct's own
    assert not t.is_valid()[0]
    with pytest.raises(ValueError, match="max_iterations = 0"):
        mp.TemporalOptimizer(euler, t)
    solver = mp.HybridIlqr(euler, num_threads=2)
    with pytest.raises(ValueError, match="num_threads = 1: must stay 2"):
        solver.set_options(mp.IlqrOptions(num_threads=1))


def test_integrators_by_name_and_options():
    names = ["cvodes_adams", "cvodes_bdf", "euler", "implicit_euler", "radau5", "rk4"]
    assert mp.integrator_names() == names
    with pytest.raises(ValueError, match="unknown integrator 'rk5'; known: cvodes_adams"):
        mp.make_integrator("rk5")
    cvodes = mp.make_integrator("cvodes_bdf", rtol=1e-10)
    assert cvodes.is_adaptive and cvodes.relative_accuracy == 1e-10
    with pytest.raises(ValueError, match="^integrator options: atol = -1: must be > 0 and finite$"):
        mp.make_integrator("cvodes_bdf", mp.IntegratorOptions(), atol=-1.0)
    assert mp.make_integrator("euler").relative_accuracy == 0.0
    assert mp.make_integrator("radau5", substeps=4).substeps == 4
    with pytest.raises(ValueError, match="substeps = 2: must be 1"):
        mp.make_integrator("cvodes_bdf", substeps=2)


def test_unknown_keywords_are_type_errors_naming_the_fields():
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_iteration'.*max_iterations"):
        mp.IlqrOptions(max_iteration=3)
    with pytest.raises(TypeError, match="'step_length'"):
        mp.Phase(step_length=0.1)  # read-only: derived from duration and steps
    with pytest.raises(TypeError):
        mp.IlqrOptions(max_iterations="many")


def test_keywords_set_the_fields_and_repr_shows_them():
    o = mp.TemporalOptions(
        method=mp.TemporalMethod.GRADIENT_DESCENT,
        learning_rate=0.5,
        inner=mp.IlqrOptions(num_threads=1, max_iterations=7),
    )
    assert o.method == mp.TemporalMethod.GRADIENT_DESCENT and o.learning_rate == 0.5
    assert o.inner.num_threads == 1 and o.inner.max_iterations == 7
    assert "learning_rate=0.5" in repr(o)


def test_model_parameters_are_validated_by_cpp():
    with pytest.raises(ValueError, match="step"):
        mp.LinearSwitchingParameters(step=-1.0)
    with pytest.raises(ValueError, match="m_b"):
        mp.HopperParameters(m_b=-1.0)
    p = mp.BrachiationParameters()
    p.mode1.m1 = -1.0  # nested structs refer to the parent's own
    with pytest.raises(ValueError, match="mode1.m1"):
        p.validate()
