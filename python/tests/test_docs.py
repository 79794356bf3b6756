"""help() documents every Options field and enum value, with the comment of its C++ header.

The test walks the module, so a field or enum value bound later without a docstring fails here
(a documented one without a header comment already fails the build: python/header_docs.py).
"""
import inspect
import pathlib
import pydoc
import re
import subprocess
import sys

import multiphase as mp

SOURCE = pathlib.Path(__file__).resolve().parents[2]


def walk_classes(owner, prefix=""):
    """Every class of the module, nested ones (EventSimulatorOptions.Method) included."""
    for name, value in vars(owner).items():
        if inspect.isclass(value) and not name.startswith("_") and value.__module__ == "multiphase":
            yield prefix + name, value
            yield from walk_classes(value, prefix + name + ".")


def is_enum(cls):
    return hasattr(cls, "__members__") and hasattr(cls, "__entries")


def options_classes():
    found = [(name, cls) for name, cls in walk_classes(mp) if name.endswith("Options")]
    assert len(found) >= 7, found  # IntegratorOptions ... HopperRunOptions
    return found


def enum_classes():
    found = [(name, cls) for name, cls in walk_classes(mp) if is_enum(cls)]
    assert len(found) >= 10, found
    return found


def test_every_options_field_has_a_docstring():
    undocumented = []
    for name, cls in options_classes():
        fields = [f for f, v in vars(cls).items() if isinstance(v, property)]
        assert fields, name
        undocumented += [f"{name}.{f}" for f in fields if not (vars(cls)[f].__doc__ or "").strip()]
    assert not undocumented, f"bound without a docstring: {undocumented}"


def test_every_enum_value_has_a_docstring():
    undocumented = []
    for name, cls in enum_classes():
        doc = cls.__doc__ or ""
        for member in cls.__members__:
            # pybind11 lists each value in the class's docstring as "  NAME : doc".
            if not re.search(rf"^  {member} : \S", doc, re.M):
                undocumented.append(f"{name}.{member}")
    assert not undocumented, f"bound without a docstring: {undocumented}"


def header_comment_above(header, declaration):
    """The // lines right above `declaration` in a header, joined as header_docs.py joins them."""
    lines = (SOURCE / header).read_text().split("\n")
    index = next(i for i, line in enumerate(lines) if line.strip().startswith(declaration))
    comment = []
    for line in reversed(lines[:index]):
        if not line.strip().startswith("//"):
            break
        comment.insert(0, line.strip()[2:].strip())
    return " ".join(comment)


def test_the_docstring_is_the_header_comment():
    assert mp.IlqrOptions.check_derivatives.__doc__ == header_comment_above("hybrid/ilqr.h", "bool check_derivatives")
    assert mp.TemporalOptions.callback.__doc__ == header_comment_above(
        "temporal/temporal_optimizer.h", "std::function<CallbackReturn(const TemporalIteration&)> callback"
    )
    # A field under a comment shared with the fields before it, and a trailing comment.
    assert mp.IlqrOptions.max_regularization.__doc__.startswith("Regularization lambda")
    assert mp.HopperRunOptions.multicycle_time.__doc__ == "Length of the unperturbed runs (s); > 0."
    assert "  FAILURE : numerical failure: " in mp.IlqrTermination.__doc__


def test_help_shows_the_field_documentation():
    text = pydoc.render_doc(mp.IlqrOptions, renderer=pydoc.plaintext)
    assert "Iterations (linearization + backward pass + line search); >= 1." in text
    text = pydoc.render_doc(mp.EventSimulatorOptions.Method, renderer=pydoc.plaintext)
    assert "BDF : Stiff (Newton" in text


def run_header_docs(tmp_path, header, binding):
    """Runs python/header_docs.py on one header and one binding file."""
    (tmp_path / "h.h").write_text(header)
    (tmp_path / "b.cc").write_text(binding)
    out = tmp_path / "docs.h"
    result = subprocess.run(
        [
            sys.executable,
            str(SOURCE / "python" / "header_docs.py"),
            "--output",
            str(out),
            "--bindings",
            str(tmp_path / "b.cc"),
            "--headers",
            str(tmp_path / "h.h"),
        ],
        capture_output=True,
        text=True,
    )
    return result, out.read_text() if out.exists() else ""


HEADER = """
struct FooOptions {
  // Above, on
  // two lines.
  int above = 1;
  int shares_it = 2;

  double beside = 0.5;  // beside,
                        // continued.
  bool undocumented = false;
  bool IsValid(std::string* error) const;
};
enum class Mode {
  kA,  // the first
  kB,
};
"""


def test_header_docs_takes_each_comment_style(tmp_path):
    result, text = run_header_docs(
        tmp_path,
        HEADER,
        "MULTIPHASE_FIELD(FooOptions, above) MULTIPHASE_FIELD(FooOptions, shares_it)\n"
        'HeaderDoc("FooOptions::beside") MULTIPHASE_ENUM_VALUE(Mode, kA)\n',
    )
    assert result.returncode == 0, result.stderr
    assert '{"FooOptions::above", "Above, on two lines."}' in text
    assert '{"FooOptions::shares_it", "Above, on two lines."}' in text
    assert '{"FooOptions::beside", "beside, continued."}' in text
    assert '{"Mode::kA", "the first"}' in text


def test_header_docs_fails_naming_a_field_without_a_comment(tmp_path):
    result, _ = run_header_docs(
        tmp_path,
        HEADER,
        "\nMULTIPHASE_FIELD(FooOptions, undocumented)\n"
        'MULTIPHASE_ENUM_VALUE(Mode, kB) HeaderDoc("FooOptions::nope")\n',
    )
    assert result.returncode == 1
    assert (
        f"b.cc:2: FooOptions::undocumented is bound with its header comment as docstring, "
        f"but {tmp_path / 'h.h'}:10 has no comment above or beside it"
    ) in result.stderr
    assert "b.cc:3: Mode::kB is bound" in result.stderr
    assert (
        "FooOptions::nope is bound with its header comment as docstring, but no header " "declares it" in result.stderr
    )
