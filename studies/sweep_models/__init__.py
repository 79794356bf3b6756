"""The models a sweep (studies/sweep.py) can run, one sample at a time, on a Dask worker: one
module each (hopper.py, brachiation.py, toy.py), one class each, registered in MODELS.

A model declares what a definition may vary (with the default it varies around: the ASSUMED
values of models/*.h, read from the bindings), its options (with their defaults: the sizes of the
C++ study, studies/hopper.cc and studies/brachiation.cc, and the solver settings of models/*.h,
HopperSolverSettings and BrachiationSolverSettings, read from the bindings: a model holds none of
its own), the quantities a sample can record and the integrators it runs on. It runs a sample
(run), summarizes the samples (summarize), says what the figures show (histograms, ...) and
writes its lines of the report (report_lines): the engine (sweep.py) and the report (report.py)
know no model by name. run_sample(model, options, values, index, seed, record) is the task: it
returns the sample's quantities, or raises (the engine records the message).

Workers import this package by name: a worker started by hand needs studies/ and build/python on
its PYTHONPATH (README.md, "Uncertainty sweeps").
"""
import os
import time


class Varied:
    """A value a sweep may vary: a scalar or a vector (varied as one factor on every entry)."""

    def __init__(self, default, doc):
        self.default = default  # a callable: the model's default, from the bindings
        self.doc = doc


def multiphase():
    import multiphase  # on the worker: imported when the first sample runs

    return multiphase


def termination(outcome):
    """The name of a run's or a summary's termination (e.g. TIME_LIMIT, CONVERGENCE)."""
    return str(outcome.termination).split(".")[-1]


class Model:
    """What every model provides. A subclass sets varied, quantities and integrators, and
    overrides default_options (read from the bindings when first asked for, as the varied values'
    defaults are), run and what it summarizes, draws and reports."""

    varied = {}
    quantities = ()
    integrators = ()
    # Options whose value is a list of choices: a definition's must be drawn from the default.
    subset_options = ()
    # Numeric options that may be 0 (every other numeric option must be > 0).
    nonnegative_options = ()

    def __init__(self):
        self._options = None

    def default_options(self):
        return {}

    @property
    def options(self):
        if self._options is None:
            self._options = self.default_options()
        return self._options

    def run(self, options, values, index):
        """One sample: its quantities (a dict), or raises."""
        raise NotImplementedError

    def summarize(self, definition, results):
        """(outcomes, distributions, extra fields of the summary) of the samples' results."""
        return {}, {}, {}

    # ---- the figures (sweep.figures): none unless a model names its histograms ----

    def histograms(self, definition):
        """(key, axis label, sample -> value) of each histogram; empty: no figures."""
        return []

    def scatter_outcome(self, definition):
        """(key, axis label, sample -> value): what each varied value is plotted against."""
        raise NotImplementedError

    def scatter_colour(self, definition):
        """(sample -> bool: green, else red; what green means)."""
        raise NotImplementedError

    def mark_histogram(self, ax, summary):
        """Marks the first histogram (e.g. with the paper's value)."""

    # ---- the report (report_sweeps.sweeps_section) ----

    def report_lines(self, summary, reference_value):
        """The model's lines under its sweep's head; reference_value(id): the paper's value, or
        None where the reference lacks it."""
        return []


from . import brachiation, hopper, toy  # noqa: E402  (the models subclass Model above)

MODELS = {"hopper": hopper.Hopper(), "brachiation": brachiation.Brachiation(), "toy": toy.Toy()}


def run_sample(model, options, values, index, seed, record):
    """The task of one sample: its recorded quantities, wall time and worker (raises on failure;
    the seed is the sample's, for a model that draws random numbers of its own)."""
    start = time.time()
    out = MODELS[model].run(options, values, index)
    result = {q: out[q] for q in record}
    return {"result": result, "wall_time": time.time() - start, "worker": f"{os.uname().nodename}:{os.getpid()}"}
