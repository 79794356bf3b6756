"""The study manifest (studies/manifest.json) and the result-file contract (studies/schema/).

One place says which studies exist, in which order `make studies` runs them, what each writes
and which result ids it owns; CMake, run_studies.py and report.py all read it through this
module. The same module validates a study's result file, paper/reference.json and
paper/acceptance.json against their JSON Schemas.

As a program (for CMake), prints a CMake list:
  manifest.py programs           the study programs, each once, in order of first use
  manifest.py quick-runs         the runs `make test` runs in --quick mode
  manifest.py needs <run>        the runs whose results <run> reads
  manifest.py program <run>      the program of <run>
  manifest.py args <run>         the extra arguments of <run>
  manifest.py out <run>          the result file of <run>, relative to paper/generated/
  manifest.py quick-label <run>  the ctest label of <run>'s quick test (fast or slow)
"""
import json
import os
import sys

import jsonschema

HERE = os.path.dirname(os.path.abspath(__file__))
MANIFEST = os.path.join(HERE, "manifest.json")
SCHEMA_DIR = os.path.join(HERE, "schema")


class ContractError(ValueError):
    """A file that breaks its contract; the message names the file and what is wrong."""


def _schema(name):
    with open(os.path.join(SCHEMA_DIR, name)) as f:
        return json.load(f)


def _validate(instance, schema, what):
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))
    if errors:
        lines = [f"{what}: {len(errors)} contract violation(s)"]
        for e in errors[:10]:
            where = "/".join(str(p) for p in e.absolute_path) or "(top level)"
            lines.append(f"  at {where}: {e.message[:300]}")
        raise ContractError("\n".join(lines))


def validate_result_file(data, what="result file"):
    """A study's result file (studies/schema/result.schema.json)."""
    _validate(data, _schema("result.schema.json"), what)


def _paper_schema(part):
    schema = _schema("reference.schema.json")
    return {"$schema": schema["$schema"], "$defs": schema["$defs"], "$ref": f"#/$defs/{part}"}


def validate_reference(data, what="paper/reference.json"):
    _validate(data, _paper_schema("reference_file"), what)


def validate_acceptance(data, what="paper/acceptance.json"):
    _validate(data, _paper_schema("acceptance_file"), what)


class Manifest:
    def __init__(self, data, what=MANIFEST):
        _validate(data, _schema("manifest.schema.json"), what)
        self.runs = data["runs"]
        names, prefixes, seen = set(), {}, []
        for run in self.runs:
            run.setdefault("program", run["name"])
            run.setdefault("args", [])
            run.setdefault("quick", True)
            run.setdefault("quick_label", "fast")
            run.setdefault("needs", [])
            run.setdefault("rename", {})
            run.setdefault("full_only", False)
            if run["name"] in names:
                raise ContractError(f"{what}: run '{run['name']}' is listed twice")
            for need in run["needs"]:
                if need not in names:
                    raise ContractError(f"{what}: run '{run['name']}' needs '{need}', which does not run before it")
            for own in run["owns"]:
                if own["prefix"] in prefixes:
                    raise ContractError(
                        f"{what}: id prefix '{own['prefix']}' is owned by both "
                        f"'{prefixes[own['prefix']]}' and '{run['name']}'"
                    )
                prefixes[own["prefix"]] = run["name"]
            names.add(run["name"])
            seen.append(run)
        self._owner = prefixes

    @classmethod
    def load(cls, path=MANIFEST):
        with open(path) as f:
            return cls(json.load(f), path)

    def run(self, name):
        for run in self.runs:
            if run["name"] == name:
                return run
        raise ContractError(f"no run '{name}' in the manifest; known: {', '.join(self.names())}")

    def names(self):
        return [run["name"] for run in self.runs]

    def programs(self):
        out = []
        for run in self.runs:
            if run["program"] not in out:
                out.append(run["program"])
        return out

    def owner(self, result_id):
        """The run that owns an id (by its first component), or None."""
        return self._owner.get(result_id.split(".")[0])

    def sections(self):
        """(prefix, title, run) for every owned prefix, in manifest order."""
        return [(own["prefix"], own["title"], run) for run in self.runs for own in run["owns"]]

    def check_ids(self, ids, what):
        """Every id must belong to a prefix the manifest knows."""
        unknown = sorted(i for i in ids if self.owner(i) is None)
        if unknown:
            raise ContractError(f"{what}: ids owned by no study of the manifest: {', '.join(unknown)}")


def rename_id(result_id, rename):
    """Applies a run's rename rules (the longest matching prefix) to one id."""
    for old in sorted(rename, key=len, reverse=True):
        if result_id.startswith(old):
            return rename[old] + result_id[len(old) :]
    return result_id


def main(argv):
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    manifest = Manifest.load()
    command = argv[0]
    if command == "programs":
        values = manifest.programs()
    elif command == "quick-runs":
        values = [run["name"] for run in manifest.runs if run["quick"]]
    elif command == "needs" and len(argv) == 2:
        values = manifest.run(argv[1])["needs"]
    elif command in ("program", "out", "quick-label") and len(argv) == 2:
        values = [manifest.run(argv[1])[command.replace("-", "_")]]
    elif command == "args" and len(argv) == 2:
        values = manifest.run(argv[1])["args"]
    else:
        print(__doc__, file=sys.stderr)
        return 2
    print(";".join(values), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
