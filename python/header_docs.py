#!/usr/bin/env python3
"""Writes header_docs.h: the comment of every field and enum value the bindings document.

The bindings name what they document by its C++ name, MULTIPHASE_FIELD(IlqrOptions,
max_iterations), MULTIPHASE_ENUM_VALUE(IlqrTermination, kFailure) or
HeaderDoc("IlqrOptions::callback") (binding_support.h). This script, run by CMake before the
module is compiled, finds each of those names in the library's headers and takes the comment
that documents it there, so that the header stays the one source of the docstring:

- the comment lines right above a declaration, or the comment after it on its line (with the
  comment lines below that are indented past the declaration: its continuation);
- a declaration without either, directly under one that had a comment above it (no blank line
  between), shares that comment: "// Line search: ...", then two fields.

A documented name that the headers do not declare, or declare without a comment, fails the
build with the binding's line and the header's.
"""

import argparse
import json
import re
import sys

KEYWORDS_TO_SKIP = {
    "using",
    "typedef",
    "friend",
    "static_assert",
    "template",
    "enum",
    "struct",
    "class",
    "public",
    "private",
    "protected",
    "explicit",
    "virtual",
    "operator",
    "namespace",
}


def mask(text):
    """The text with comments and string/char literals blanked (newlines kept), so that
    braces, commas and semicolons can be counted on it."""
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out[i] = " "
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            for k in range(i, end):
                if text[k] != "\n":
                    out[k] = " "
            i = end
        elif text[i] in "\"'":
            quote = text[i]
            k = i + 1
            while k < n and text[k] != quote:
                k += 2 if text[k] == "\\" else 1
            for j in range(i + 1, min(k, n)):
                out[j] = " "
            i = k + 1
        else:
            i += 1
    return "".join(out)


def line_comment(line):
    """(column, text) of the // comment on a line, or None."""
    code = mask(line)
    for col in range(len(line)):
        if line.startswith("//", col) and code[col] == " " and line[:col].count('"') % 2 == 0:
            return col, line[col + 2 :].strip()
    return None


class Header:
    def __init__(self, path):
        self.path = path
        self.text = open(path, encoding="utf-8").read()
        self.masked = mask(self.text)
        self.lines = self.text.split("\n")
        self.line_starts = [0]
        for line in self.lines:
            self.line_starts.append(self.line_starts[-1] + len(line) + 1)

    def line_of(self, offset):
        lo, hi = 0, len(self.line_starts) - 1
        while lo < hi - 1:
            mid = (lo + hi) // 2
            if self.line_starts[mid] <= offset:
                lo = mid
            else:
                hi = mid
        return lo  # 0-based

    def matching_brace(self, open_offset):
        depth = 0
        for i in range(open_offset, len(self.masked)):
            c = self.masked[i]
            if c == "{":
                depth += 1
            elif c == "}":
                depth -= 1
                if depth == 0:
                    return i
        raise ValueError(f"{self.path}: unbalanced brace at line {self.line_of(open_offset) + 1}")


def statements(header, begin, end, enum):
    """The top-level statements of a body (enumerators for an enum) as (start, end) offsets."""
    masked = header.masked
    result = []
    i = begin
    while i < end:
        while i < end and masked[i].isspace():
            i += 1
        if i >= end:
            break
        start, depth = i, 0
        function_body = False
        while i < end:
            c = masked[i]
            if c in "({[":
                if c == "{" and depth == 0 and not enum:
                    head = masked[start:i]
                    function_body = "(" in strip_templates(head) and "=" not in head
                depth += 1
            elif c in ")}]":
                depth -= 1
                if depth == 0 and c == "}" and function_body:
                    i += 1
                    if i < end and masked[i] == ";":
                        i += 1
                    break
            elif depth == 0 and c == (";" if not enum else ","):
                i += 1
                break
            elif (
                depth == 0
                and c == ":"
                and not enum
                and re.fullmatch(r"\s*(public|private|protected)\s*", masked[start:i])
            ):
                i += 1
                break
            i += 1
        result.append((start, i))
    return result


def strip_templates(code):
    previous = None
    while previous != code:
        previous = code
        code = re.sub(r"<[^<>]*>", "", code)
    return code


def declared_names(code, enum):
    """The names a statement declares (none for a function, a type or an access specifier)."""
    code = " ".join(code.split()).rstrip(";,").strip()
    if not code:
        return []
    if enum:
        return [re.match(r"(\w+)", code).group(1)]
    first = re.match(r"\w+", code)
    if first is None or first.group(0) in KEYWORDS_TO_SKIP or code.startswith("~"):
        return []
    code = strip_templates(code)
    if "(" in code.split("=")[0].split("{")[0]:
        return []  # a function or constructor
    names, depth, part = [], 0, ""
    for c in code + ",":
        if c in "({[":
            depth += 1
        elif c in ")}]":
            depth -= 1
        if c == "," and depth == 0:
            declarator = re.split(r"[={]", part)[0].strip()
            match = re.search(r"(\w+)\s*(\[[^\]]*\])?$", declarator)
            if match:
                names.append(match.group(1))
            part = ""
        else:
            part += c
    return names


def document_body(header, begin, end, enum, qualified, docs):
    """Adds 'Type::member' -> [doc or None, header, 1-based line] for one body's members."""
    starts_on = {}
    for span in statements(header, begin, end, enum):
        starts_on.setdefault(header.line_of(span[0]), []).append(span)
    pending, group, continued = [], None, None  # continued: (names, column) of a trailing one
    line_no, last_line = header.line_of(begin), header.line_of(end)
    while line_no <= last_line:
        line = header.lines[line_no]
        if line_no in starts_on:
            # Every statement that starts on this line (enumerators may share one).
            starting = starts_on[line_no]
            last_end_line = max(header.line_of(span[1] - 1) for span in starting)
            comment = line_comment(header.lines[last_end_line])
            if comment is None and last_end_line != line_no:
                comment = line_comment(line)
            all_names = [declared_names(header.masked[a:b], enum) for a, b in starting]
            trailing = comment[1] if comment and len(starting) == 1 else None
            above = " ".join(pending) if pending else None
            for name in sum(all_names, []):
                docs[qualified + "::" + name] = [trailing or above or group, header.path, line_no + 1]
            if not any(all_names):
                group = None  # a function, a type or an access specifier ends a group
            elif above:
                group = above
            continued = (sum(all_names, []), comment[0]) if trailing else None
            pending = []
            line_no = last_end_line + 1
            continue
        comment = line_comment(line)
        if not line.strip():
            pending, group, continued = [], None, None
        elif comment is not None and not mask(line).strip():
            indent = len(line) - len(line.lstrip())
            if continued and indent >= continued[1]:
                for name in continued[0]:
                    docs[qualified + "::" + name][0] += " " + comment[1]
            else:
                continued = None
                pending.append(comment[1])
        line_no += 1


def parse_header(path, docs):
    header = Header(path)
    opening = re.compile(r"\b(struct|class|enum\s+class|enum)\s+(\w+)\b[^;{}()]*\{")
    bodies = []  # (begin, end, name, enum)
    for match in opening.finditer(header.masked):
        brace = match.end() - 1
        bodies.append((brace + 1, header.matching_brace(brace), match.group(2), match.group(1).startswith("enum")))
    for begin, end, name, enum in bodies:
        outer = [b[2] for b in bodies if b[0] < begin and end <= b[1] and not b[3]]
        qualified = "::".join(outer + [name])
        # Only the body's own level: nested bodies are statements here and parsed on their own.
        document_body(header, begin, end, enum, qualified, docs)


def used_names(paths):
    """'Type::member' -> 'file:line' of its first use in the bindings."""
    patterns = [
        re.compile(r"MULTIPHASE_FIELD\(\s*([\w:]+)\s*,\s*(\w+)\s*\)"),
        re.compile(r"MULTIPHASE_ENUM_VALUE\(\s*([\w:]+)\s*,\s*(\w+)\s*\)"),
        re.compile(r"HeaderDoc\(\s*\"([\w:]+)::(\w+)\"\s*\)"),
    ]
    used = {}
    for path in paths:
        text = open(path, encoding="utf-8").read()
        for pattern in patterns:
            for match in pattern.finditer(text):
                name = match.group(1) + "::" + match.group(2)
                line = text.count("\n", 0, match.start()) + 1
                used.setdefault(name, f"{path}:{line}")
    return used


def cxx_string(text):
    return json.dumps(text, ensure_ascii=False)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--output", required=True)
    parser.add_argument("--bindings", nargs="+", required=True)
    parser.add_argument("--headers", nargs="+", required=True)
    args = parser.parse_args()

    docs = {}
    for path in args.headers:
        parse_header(path, docs)
    used = used_names(args.bindings)
    errors = []
    for name, where in sorted(used.items()):
        # A name the bindings qualify less than the headers do (nested in a namespace-free
        # struct) is matched on its suffix.
        found = docs.get(name)
        if found is None:
            candidates = [k for k in docs if k.endswith("::" + name)]
            found = docs[candidates[0]] if len(candidates) == 1 else None
        if found is None:
            errors.append(
                f"{where}: {name} is bound with its header comment as docstring, but "
                "no header declares it as a field or enum value"
            )
        elif not found[0]:
            errors.append(
                f"{where}: {name} is bound with its header comment as docstring, but "
                f"{found[1]}:{found[2]} has no comment above or beside it: write one "
                "there (it is the Python docstring)"
            )
    if errors:
        sys.stderr.write("header_docs.py: " + "\nheader_docs.py: ".join(errors) + "\n")
        return 1

    entries = []
    for name in sorted(used):
        found = docs.get(name) or docs[[k for k in docs if k.endswith("::" + name)][0]]
        entries.append(f"    {{{cxx_string(name)}, {cxx_string(found[0])}}},")
    content = "\n".join(
        [
            "// Generated by python/header_docs.py from the library's headers: do not edit (edit the",
            "// comment in the header instead).",
            "#ifndef MULTIPHASE_PYTHON_HEADER_DOCS_H_",
            "#define MULTIPHASE_PYTHON_HEADER_DOCS_H_",
            "",
            "namespace multiphase {",
            "namespace python {",
            "",
            "struct HeaderDocEntry {",
            "  const char* name;",
            "  const char* doc;",
            "};",
            "",
            "// Sorted by name.",
            "inline constexpr HeaderDocEntry kHeaderDocs[] = {",
            *entries,
            "};",
            "",
            "}  // namespace python",
            "}  // namespace multiphase",
            "",
            "#endif  // MULTIPHASE_PYTHON_HEADER_DOCS_H_",
            "",
        ]
    )
    try:
        unchanged = open(args.output, encoding="utf-8").read() == content
    except OSError:
        unchanged = False
    if not unchanged:  # an unchanged header does not recompile the module
        with open(args.output, "w", encoding="utf-8") as out:
            out.write(content)
    return 0


if __name__ == "__main__":
    sys.exit(main())
