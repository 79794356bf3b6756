"""How the report (studies/report.py) writes a value, shared with the modules that write parts of
it: the studies' notes (*_notes.py) and the sweep models' lines (sweep_models/)."""

# The integrators in the order the report names them.
INTEGRATOR_ORDER = ("euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf", "cvodes_adams")
# The keys of a result entry that are not an integrator's value.
META_KEYS = ("paper", "note")


def is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def fmt(value):
    """A short cell: numbers to 4 significant digits, booleans yes/no, numeric lists in parentheses."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        if all(is_number(v) for v in value):
            return "(" + ", ".join(fmt(v) for v in value) + ")"
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k} {fmt(v)}" for k, v in value.items())
    return str(value).replace("|", "/").replace("\n", " ")


def value_of(results, rid, integrator="cvodes_bdf"):
    entry = results.get(rid, {})
    return entry.get(integrator)


def short(text, limit=60):
    """The head of a long status string (e.g. a termination with its reason)."""
    text = str(text)
    return text if len(text) <= limit else text[: limit - 3].rstrip() + "..."


def share(o):
    """A sweep's fraction: k/n = fraction [95% Wilson interval]."""
    if not o or not o.get("n"):
        return "-"
    lo, hi = o["wilson95"]
    return f"{o['k']}/{o['n']} = {o['fraction']:.2f} [{lo:.2f}, {hi:.2f}]"


def spread(d, digits=3):
    """A sweep's distribution: median [quartiles]."""
    if not d or not d.get("n"):
        return "-"
    return f"{d['median']:.{digits}g} [{d['q1']:.{digits}g}, {d['q3']:.{digits}g}]"


def format_number(value):
    """As the studies' C++ FormatNumber (core/validation.cc) writes a number: an ostream at
    precision 10, i.e. C's %.10g."""
    return "%.10g" % value


def format_vector(values):
    """As the studies' C++ FormatVector writes a vector: [a, b, c], each by format_number."""
    return "[" + ", ".join(format_number(v) for v in values) + "]"
