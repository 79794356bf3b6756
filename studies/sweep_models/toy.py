"""A toy model for the tests of the engine: y = a * b, and failures on demand."""
import os
import time

from sweep_statistics import distribution, fraction

from . import Model, Varied


class Toy(Model):
    varied = {"a": Varied(lambda: 1.0, "a number"), "b": Varied(lambda: [1.0, 2.0], "a vector")}
    quantities = ("y", "positive", "pid")
    integrators = ("none",)
    nonnegative_options = ("sleep",)

    def default_options(self):
        return {"sleep": 0.0, "fail_indices": [], "fail_marker": ""}

    def run(self, options, values, index):
        if options["sleep"]:
            time.sleep(options["sleep"])
        # Fails while the marker file exists (a test removes it, then reruns the sweep).
        if index in options["fail_indices"] and options["fail_marker"] and os.path.exists(options["fail_marker"]):
            raise RuntimeError(f"sample {index} fails on purpose (marker {options['fail_marker']})")
        y = values["a"] * sum(values["b"])
        return {"y": y, "positive": y > 0, "pid": os.getpid()}

    def summarize(self, definition, results):
        return (
            {"positive": fraction(results, lambda x: x["positive"])},
            {"y": distribution(x["y"] for x in results)},
            {},
        )
