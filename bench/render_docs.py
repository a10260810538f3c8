"""Render the benchmark numbers of README.md and BENCHMARKS.md from ``bench/results/*.json``.

    python bench/render_docs.py            # rewrite README.md and BENCHMARKS.md in place
    python bench/render_docs.py --check    # exit 1 listing every quoted number that differs

Two kinds of marker (HTML comments, invisible in the rendered markdown; bench/README.md has the
full description):

* a **block** ``<!-- rendered: NAME [FILE.json] -->`` ... ``<!-- /rendered -->``: everything
  between the two lines is the output of the table function ``NAME`` (``BLOCKS`` of
  ``bench/doc_tables.py``) on the
  JSON file (default ``NAME.json``);
* an **inline number** ``<!-- n: FILE.json:PATH:FORMAT -->TEXT<!-- /n -->``: ``TEXT`` is the
  value at ``PATH`` in ``bench/results/FILE.json`` formatted with the Python format spec
  ``FORMAT``. ``PATH`` is dot-separated: a dict key, a list index, ``[key=value]`` (the first
  list element whose ``key`` is ``value``), ``[key!=value]`` / ``[key^=prefix]`` (every element
  whose ``key`` differs / starts so), ``[literal.key]`` (a key holding dots) or ``*``
  (every element); then ``~`` transforms (not ``|``: that would split a markdown table cell):
  ``min``, ``max``, ``median``, ``sum``, ``count``, ``abs``, ``range`` (``lo-hi``), ``join``
  (``a, b``), ``join/`` (``a / b``), ``*K`` / ``/K`` (scale by ``K``).

A marker that cites a missing file or key is an error in both modes (never rendered as text).
Standard library only; no benchmark is run.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from doc_tables import BLOCKS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
DOCS = ("README.md", "BENCHMARKS.md")

INLINE = re.compile(r"<!-- n: (?P<ref>[^>]*?) -->(?P<text>.*?)<!-- /n -->", re.S)
BLOCK = re.compile(r"(?P<open><!-- rendered: (?P<name>[\w.-]+)(?: (?P<file>[\w.-]+\.json))? -->\n)"
                   r"(?P<body>.*?)(?P<close><!-- /rendered -->)", re.S)


class RenderError(Exception):
    """A marker that cannot be rendered: unknown block, missing file or key, bad format."""


@dataclass(frozen=True)
class Mismatch:
    doc: str
    line: int
    ref: str
    doc_says: str
    result: str

    def __str__(self) -> str:
        a = self.doc_says if "\n" not in self.doc_says else "(block)"
        b = self.result if "\n" not in self.result else "(block)"
        return f"{self.doc}:{self.line}: {self.ref}: the doc says {a!r}, the result is {b!r}"


# ---------------------------------------------------------------- values


def load(name: str, results: Path) -> dict:
    path = results / name
    if not path.is_file():
        raise RenderError(f"no results file bench/results/{name}")
    return json.loads(path.read_text())


def _split_path(path: str) -> list[str]:
    parts, cur, depth = [], "", 0
    for ch in path:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "." and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    return [p for p in parts if p]


def _step(obj, part: str, where: str):
    """One path component on one object; returns a list of values (``*`` fans out)."""
    if part == "*":
        if isinstance(obj, dict):
            return list(obj.values())
        if isinstance(obj, list):
            return list(obj)
        raise RenderError(f"{where}: '*' on a {type(obj).__name__}")
    m = re.fullmatch(r"\[([^=!^\]]+)(!=|\^=)([^\]]*)\]", part)
    if m:
        if not isinstance(obj, list):
            raise RenderError(f"{where}: [{m[1]}{m[2]}...] on a {type(obj).__name__}")
        keep = [e for e in obj if isinstance(e, dict) and m[1] in e
                and ((str(e[m[1]]) != m[3]) if m[2] == "!=" else str(e[m[1]]).startswith(m[3]))]
        if not keep:
            raise RenderError(f"{where}: no element with {m[1]} {m[2]} {m[3]!r}")
        return keep
    m = re.fullmatch(r"\[([^=\]]+)=([^\]]*)\]", part)
    if m:
        if not isinstance(obj, list):
            raise RenderError(f"{where}: [{m[1]}=...] on a {type(obj).__name__}")
        for e in obj:
            if isinstance(e, dict) and str(e.get(m[1])) == m[2]:
                return [e]
        raise RenderError(f"{where}: no element with {m[1]} = {m[2]!r}")
    key = part[1:-1] if part.startswith("[") and part.endswith("]") else part
    if isinstance(obj, dict):
        if key not in obj:
            raise RenderError(f"{where}: missing key {key!r}")
        return [obj[key]]
    if isinstance(obj, list) and re.fullmatch(r"-?\d+", key):
        i = int(key)
        if not -len(obj) <= i < len(obj):
            raise RenderError(f"{where}: index {i} out of range ({len(obj)} elements)")
        return [obj[i]]
    raise RenderError(f"{where}: cannot take {key!r} of a {type(obj).__name__}")


def lookup(doc: dict, path: str, where: str):
    """The value at ``path`` (a list when the path holds a ``*``)."""
    values, fanned = [doc], False
    for part in _split_path(path):
        fanned |= part == "*" or bool(re.fullmatch(r"\[[^\]]*(!=|\^=)[^\]]*\]", part))
        values = [v for o in values for v in _step(o, part, where)]
    return values if fanned else values[0]


def _fmt(v, spec: str, where: str) -> str:
    try:
        return format(v, spec)
    except (ValueError, TypeError) as e:
        raise RenderError(f"{where}: cannot format {v!r} with {spec!r} ({e})") from None


def inline_value(ref: str, results: Path) -> str:
    """The text an inline marker ``FILE.json:PATH[~TRANSFORM...]:FORMAT`` stands for."""
    if "|" in ref:
        raise RenderError(f"{ref}: '|' splits a markdown table cell; transforms follow '~'")
    try:
        file, rest = ref.split(":", 1)
        path, spec = rest.rsplit(":", 1)
    except ValueError:
        raise RenderError(f"{ref}: not FILE.json:PATH:FORMAT") from None
    path, *transforms = path.split("~")
    v = lookup(load(file, results), path, ref)
    for t in transforms:
        nums = v if isinstance(v, list) else [v]
        if t in ("min", "max", "sum", "median", "count", "range", "join", "join/") and not isinstance(v, list):
            raise RenderError(f"{ref}: '{t}' needs a list ('*' in the path)")
        if t == "min":
            v = min(nums)
        elif t == "max":
            v = max(nums)
        elif t == "sum":
            v = sum(nums)
        elif t == "median":
            v = statistics.median(nums)
        elif t == "count":
            v = len(nums)
        elif t == "abs":
            v = [abs(x) for x in nums] if isinstance(v, list) else abs(v)
        elif t == "range":
            return f"{_fmt(min(nums), spec, ref)}-{_fmt(max(nums), spec, ref)}"
        elif t in ("join", "join/"):
            return (", " if t == "join" else " / ").join(_fmt(x, spec, ref) for x in nums)
        elif re.fullmatch(r"[*/][-+0-9.eE]+", t):
            k = float(t[1:]) if t[0] == "*" else 1.0 / float(t[1:])
            v = [x * k for x in nums] if isinstance(v, list) else v * k
        else:
            raise RenderError(f"{ref}: unknown transform {t!r}")
    if isinstance(v, (list, dict)):
        raise RenderError(f"{ref}: the path gives a {type(v).__name__}, not a number (add a transform)")
    return _fmt(v, spec, ref)


# ---------------------------------------------------------------- documents


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def render_text(text: str, doc: str = "<doc>", results: Path = RESULTS, blocks=None):
    """``(new text, mismatches, errors)`` for one document's text."""
    blocks = BLOCKS if blocks is None else blocks
    mismatches, errors = [], []

    def block(m):
        name, file = m["name"], m["file"] or f"{m['name']}.json"
        ref = f"rendered: {name} {file}"
        try:
            if name not in blocks:
                raise RenderError(f"unknown block {name!r} (known: {', '.join(sorted(blocks))})")
            try:
                body = blocks[name](load(file, results)) + "\n"
            except (KeyError, IndexError, TypeError) as e:
                raise RenderError(f"{ref}: the results lack {e}") from None
        except RenderError as e:
            errors.append(f"{doc}:{_line(text, m.start())}: {e}")
            return m[0]
        if body != m["body"]:
            mismatches.append(Mismatch(doc, _line(text, m.start()), ref, m["body"], body))
        return m["open"] + body + m["close"]

    def inline(m):
        try:
            value = inline_value(m["ref"].strip(), results)
        except RenderError as e:
            errors.append(f"{doc}:{_line(text, m.start())}: {e}")
            return m[0]
        if value != m["text"]:
            mismatches.append(Mismatch(doc, _line(text, m.start()), m["ref"].strip(), m["text"], value))
        return f"<!-- n: {m['ref']} -->{value}<!-- /n -->"

    out = BLOCK.sub(block, text)
    out = INLINE.sub(inline, out)
    return out, mismatches, errors


def run(paths, check: bool, results: Path = RESULTS) -> int:
    bad = 0
    for p in paths:
        p = Path(p)
        text = p.read_text()
        new, mismatches, errors = render_text(text, p.name, results)
        for e in errors:
            print(f"ERROR {e}", file=sys.stderr)
        for mm in mismatches:
            print(("DIFFERS " if check else "updated ") + str(mm), file=sys.stderr)
        bad += len(errors) + (len(mismatches) if check else 0)
        if not check and new != text:
            p.write_text(new)
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="change nothing; exit 1 if a quoted number differs")
    ap.add_argument("docs", nargs="*", default=[str(ROOT / d) for d in DOCS])
    args = ap.parse_args(argv)
    return run(args.docs, args.check)


if __name__ == "__main__":
    sys.exit(main())
