"""The docs cannot drift: every benchmark number README.md and BENCHMARKS.md quote is the one
in ``bench/results/*.json`` (``bench/render_docs.py``), they point to nothing outside the
repository, and every module path they (and ``docs/``) name exists. No benchmark runs here."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

import render_docs  # noqa: E402

PKG = ROOT / "wrenchplan"
DOCS = [ROOT / "README.md", ROOT / "BENCHMARKS.md"]
DOC_PAGES = sorted((ROOT / "docs").glob("**/*.md"))


# ---------------------------------------------------------------- the real docs


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_quoted_number_is_the_result_it_cites(doc):
    text = doc.read_text()
    new, mismatches, errors = render_docs.render_text(text, doc.name)
    assert not errors, "\n".join(errors)
    assert not mismatches, "run `python bench/render_docs.py`:\n" + "\n".join(map(str, mismatches))
    assert new == text


def test_the_docs_are_rendered_not_typed():
    """The reference plans are one table, rendered in both files; the benches' tables are blocks."""
    readme, bench = (p.read_text() for p in DOCS)
    for text in (readme, bench):
        assert len(re.findall(r"<!-- rendered: reference_plans -->", text)) == 1
    assert len(render_docs.BLOCK.findall(bench)) >= 12
    assert len(render_docs.INLINE.findall(readme)) >= 15 and len(render_docs.INLINE.findall(bench)) >= 15
    assert render_docs.main(["--check"]) == 0


def test_an_altered_number_is_caught_and_rendered_back(tmp_path, capsys):
    original = (ROOT / "BENCHMARKS.md").read_text()
    m = next(render_docs.INLINE.finditer(original))
    altered = original[:m.start("text")] + "9" + m["text"] + original[m.end("text"):]
    # and one cell of a rendered table
    row = re.search(r"^\| bilateral_I \| 0\.115 N m \|", altered, re.M)
    assert row
    altered = altered[:row.start()] + "| bilateral_I | 0.116 N m |" + altered[row.end():]
    doc = tmp_path / "BENCHMARKS.md"
    doc.write_text(altered)

    assert render_docs.main(["--check", str(doc)]) == 1
    err = capsys.readouterr().err
    assert m["ref"].strip() in err and "9" + m["text"] in err
    assert "rendered: reference_plans" in err
    assert doc.read_text() == altered  # --check changes nothing

    assert render_docs.main([str(doc)]) == 0
    assert doc.read_text() == original
    assert render_docs.main(["--check", str(doc)]) == 0


# ---------------------------------------------------------------- the renderer on its own


@pytest.fixture
def results(tmp_path):
    d = tmp_path / "results"
    d.mkdir()
    (d / "r.json").write_text(json.dumps({
        "rows": [{"task": "a", "s": 0.123, "t": 2.0}, {"task": "extra/b", "s": 1.5, "t": 3.0},
                 {"task": "c", "s": -0.25, "t": 4.0}],
        "dotted": {"x.y": 0.0125}, "ratio": 2.1259, "label": "40/40"}))
    return d


@pytest.mark.parametrize("ref, text", [
    ("r.json:ratio:.2f", "2.13"),
    ("r.json:label:s", "40/40"),
    ("r.json:rows.1.s:.1f", "1.5"),
    ("r.json:rows.[task=extra/b].t:.0f", "3"),
    ("r.json:rows.*.s~range:.2f", "-0.25-1.50"),
    ("r.json:rows.[task!=c].s~max:.3f", "1.500"),
    ("r.json:rows.[task^=extra].s~count:d", "1"),
    ("r.json:rows.*.t~join:.0f", "2, 3, 4"),
    ("r.json:rows.*.t~median:.1f", "3.0"),
    ("r.json:dotted.[x.y]~*1000:.1f", "12.5"),
    ("r.json:rows.*.s~abs~max:.2f", "1.50"),
])
def test_inline_values(results, ref, text):
    assert render_docs.inline_value(ref, results) == text


@pytest.mark.parametrize("ref, why", [
    ("r.json:rows.[task=zz].s:.2f", "no element with task = 'zz'"),
    ("r.json:missing:.2f", "missing key 'missing'"),
    ("r.json:rows.7.s:.2f", "out of range"),
    ("gone.json:ratio:.2f", "no results file"),
    ("r.json:rows:.2f", "not a number"),
    ("r.json:rows.*.s:.2f", "not a number"),
    ("r.json:ratio~range:.2f", "needs a list"),
    ("r.json:ratio~bogus:.2f", "unknown transform"),
    ("r.json:label:.2f", "cannot format"),
    ("r.json:ratio", "not FILE.json:PATH:FORMAT"),
    ("r.json:rows.*.s|max:.2f", "splits a markdown table cell"),
])
def test_a_marker_citing_nothing_is_an_error(results, ref, why):
    with pytest.raises(render_docs.RenderError, match=re.escape(why)):
        render_docs.inline_value(ref, results)
    text = f"x <!-- n: {ref} -->1<!-- /n --> y\n"
    new, mismatches, errors = render_docs.render_text(text, "doc.md", results)
    assert new == text and not mismatches and len(errors) == 1 and "doc.md:1:" in errors[0]


def test_errors_fail_both_modes(results, tmp_path, monkeypatch):
    doc = tmp_path / "doc.md"
    doc.write_text("ok <!-- n: r.json:ratio:.2f -->2.13<!-- /n -->\n<!-- n: r.json:nokey:.2f -->1<!-- /n -->\n")
    assert render_docs.run([doc], check=True, results=results) == 1
    assert render_docs.run([doc], check=False, results=results) == 1
    doc.write_text("ok <!-- n: r.json:ratio:.2f -->2.13<!-- /n -->\n")
    assert render_docs.run([doc], check=True, results=results) == 0


def test_blocks_unknown_missing_and_rendered(results):
    blocks = {"tasks": lambda r: "\n".join(f"| {x['task']} | {x['s']:.2f} |" for x in r["rows"])}
    text = "a\n<!-- rendered: tasks r.json -->\nstale\n<!-- /rendered -->\nb\n"
    new, mismatches, errors = render_docs.render_text(text, "d.md", results, blocks)
    assert not errors and len(mismatches) == 1
    assert new == "a\n<!-- rendered: tasks r.json -->\n| a | 0.12 |\n| extra/b | 1.50 |\n| c | -0.25 |\n<!-- /rendered -->\nb\n"
    assert render_docs.render_text(new, "d.md", results, blocks)[1:] == ([], [])
    for bad, why in (("<!-- rendered: nope r.json -->\n<!-- /rendered -->\n", "unknown block"),
                     ("<!-- rendered: tasks gone.json -->\n<!-- /rendered -->\n", "no results file"),
                     ("<!-- rendered: tasks -->\n<!-- /rendered -->\n", "no results file bench/results/tasks.json")):
        out, mm, errs = render_docs.render_text(bad, "d.md", results, blocks)
        assert out == bad and not mm and len(errs) == 1 and why in errs[0]
    broken = {"tasks": lambda r: r["nothing"]}
    errs = render_docs.render_text(text, "d.md", results, broken)[2]
    assert len(errs) == 1 and "lack" in errs[0]


# ---------------------------------------------------------------- nothing outside the repository


def _shipped_texts():
    yield from DOCS
    yield from DOC_PAGES
    yield from sorted(PKG.rglob("*.py"))


def test_no_reference_outside_the_repository():
    bad = []
    for p in _shipped_texts():
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if re.search(r"shared/reference|\.\./shared\b|/work/shared", line):
                bad.append(f"{p.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not bad, "\n".join(bad)


def test_the_docs_name_no_method_file_a_clone_lacks():
    """README, BENCHMARKS and docs/ point to docs/method.md, not to the thesis's METHOD.md."""
    bad = [f"{p.relative_to(ROOT)}:{i}" for p in (*DOCS, *DOC_PAGES)
           for i, line in enumerate(p.read_text().splitlines(), 1) if re.search(r"METHOD\.md|thesis\.md", line)]
    assert not bad, bad
    readme = (ROOT / "README.md").read_text()
    assert "(docs/method.md)" in readme and "(docs/where_to_change.md)" in readme


# ---------------------------------------------------------------- module paths the docs name exist

TOP = ({p.stem for p in PKG.glob("*.py")} | {p.name for p in PKG.iterdir() if (p / "__init__.py").is_file()}) - {"__init__"}


def _defines(src: str, name: str) -> bool:
    n = re.escape(name)
    return re.search(rf"(?m)^\s*(?:def|class)\s+{n}\b|^\s*{n}\s*[:=]|\b{n}\b", src) is not None


def resolves(parts) -> bool:
    """``parts`` (below ``wrenchplan``) name a module, or a module and a name it defines."""
    for k in range(len(parts), 0, -1):
        f = PKG.joinpath(*parts[:k])
        src = f.with_suffix(".py") if f.with_suffix(".py").is_file() else f / "__init__.py"
        if src.is_file():
            rest = parts[k:]
            return not rest or _defines(src.read_text(), rest[0])
    return False


def missing_paths(text: str, relative: bool) -> list:
    """Backticked module and file paths in ``text`` that do not exist. ``relative``: also
    dotted names below ``wrenchplan`` (``solve.ik``), as the Architecture section writes them."""
    out = []
    for tok in re.findall(r"`([^`\s]+)`", text):
        tok = tok.rstrip(".,;:")
        m = re.fullmatch(r"(wrenchplan/[\w/]+\.py)", tok)
        if m:
            out += [] if (ROOT / m[1]).is_file() else [tok]
            continue
        m = re.fullmatch(r"((?:robots|tasks|scenarios|examples|bench|tests|docs)/[\w./-]+?)(?:::(\w+))?", tok)
        if m and "*" not in tok:
            p = ROOT / m[1]
            ok = p.exists() and (not m[2] or re.search(rf"def {m[2]}\b", p.read_text()) is not None)
            out += [] if ok else [tok]
            continue
        m = re.fullmatch(r"wrenchplan((?:\.\w+)+)", tok)
        if m:
            out += [] if resolves(m[1][1:].split(".")) else [tok]
            continue
        if relative:
            m = re.fullmatch(r"([a-z_]\w*)((?:\.\w+)*)(?:\(.*\))?", tok)
            if m and m[1] in TOP and not re.search(r"\.(py|yaml|json|md|nc|png|html|glb)$", tok):
                out += [] if resolves(tok.split("(")[0].split(".")) else [tok]
    return out


def test_path_checker_is_not_blind():
    assert missing_paths("`wrenchplan/solve/ik.py` `solve.ik` `wrenchplan.solve.ik.solve_pmi_ik`", True) == []
    assert missing_paths("`wrenchplan/bounds.py` `state_check` `solve.nothing` `io.native_output` "
                         "`wrenchplan.statics.stiffness.no_such_fn` `tests/test_architecture.py::test_nope`",
                         True) == ["wrenchplan/bounds.py", "solve.nothing", "io.native_output",
                                   "wrenchplan.statics.stiffness.no_such_fn", "tests/test_architecture.py::test_nope"]


def test_every_module_path_the_docs_name_exists():
    readme = (ROOT / "README.md").read_text()
    arch = readme[readme.index("## Architecture"):readme.index("## Development")]
    bad = {"README.md": missing_paths(readme, False), "README.md Architecture": missing_paths(arch, True),
           "BENCHMARKS.md": missing_paths((ROOT / "BENCHMARKS.md").read_text(), False)}
    for p in DOC_PAGES:
        bad[str(p.relative_to(ROOT))] = missing_paths(p.read_text(), True)
    assert not any(bad.values()), {k: v for k, v in bad.items() if v}
    assert len(DOC_PAGES) >= 2
