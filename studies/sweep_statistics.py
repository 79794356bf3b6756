"""The statistics of a sweep's summary (studies/sweep.py), shared by the engine and the models'
summaries (studies/sweep_models/): fractions with their 95% Wilson intervals, distributions."""
import math


def wilson(k, n, z=1.959963984540054):
    """The 95% Wilson score interval of k successes in n trials ([nan, nan] for n = 0)."""
    if n == 0:
        return [float("nan"), float("nan")]
    p = k / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return [max(0.0, centre - half), min(1.0, centre + half)]


def fraction(samples, test):
    flags = [bool(test(s)) for s in samples]
    k, n = sum(flags), len(flags)
    return {"k": k, "n": n, "fraction": k / n if n else None, "wilson95": wilson(k, n)}


def distribution(values):
    import numpy as np

    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"n": 0}
    q = np.percentile(v, [0, 25, 50, 75, 100])
    return {"n": int(v.size), "min": q[0], "q1": q[1], "median": q[2], "q3": q[3], "max": q[4], "mean": float(v.mean())}
