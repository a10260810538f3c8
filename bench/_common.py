"""Shared bits of the benchmark scripts: paths and run provenance."""

from __future__ import annotations

import subprocess
from pathlib import Path

from doc_tables import side_by_side_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"


def provenance() -> dict:
    """Commit and uncommitted library files at run time (the library changes under the benches)."""

    def git(*a):
        try:
            return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, timeout=10).stdout
        except Exception:  # pragma: no cover - no git
            return ""
    return {"git_head": git("rev-parse", "HEAD").strip(),
            "modified_library_files": [line[3:] for line in git("status", "--porcelain", "wrenchplan").splitlines()]}


def publish(out: Path, md: str) -> int:
    """Write the markdown summary beside ``out`` (the JSON file) and print it.

    README.md and BENCHMARKS.md quote the JSON, not this summary: after a bench run,
    ``python bench/render_docs.py`` renders their numbers again (``--check`` lists what differs)."""
    out.with_suffix(".md").write_text(md + "\n")
    print(md)
    print(f"\nwritten {out}")
    return 0


def per_task_main(name: str, doc: str, tasks, repeats: int, bench_task, summary_markdown, argv=None) -> int:
    """The ``main`` of a bench that times each task ``--repeats`` times (``--tasks a,b``; default
    ``tasks``): ``bench_task(task, repeats)`` per task, the JSON written after each (with the
    load average and provenance), then ``summary_markdown(result)`` published."""
    import argparse
    import json
    import os

    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=repeats)
    ap.add_argument("--tasks", default="")
    ap.add_argument("--out", default=str(RESULTS / f"{name}.json"))
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.tasks.split(",") if n.strip()] or list(tasks)
    res = {"provenance": provenance(), "benchmark": name, "cpus": os.cpu_count(), "repeats": args.repeats,
           "loadavg_start": os.getloadavg(), "tasks": []}
    out = Path(args.out)
    for task in names:
        res["tasks"].append(bench_task(task, args.repeats))
        res["loadavg_end"] = os.getloadavg()
        out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, summary_markdown(res))


def side_by_side_markdown(res: dict, title: str, note: str, extra: tuple, same: str, cells) -> str:
    """The summary of a :func:`per_task_main` bench comparing ``one_process_s`` and ``forked_s``
    per task: ``extra`` column names, ``same`` the name of the equality column, ``cells(t)``
    their strings for task record ``t`` (the last one yes/no). The table is the docs' one
    (``doc_tables.side_by_side_table``)."""
    return "\n".join([f"### {title} (median of {res['repeats']}, alternating)", "",
                      f"Load average {res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end; "
                      f"{res['cpus']} CPUs.{(' ' + note) if note else ''}", "",
                      *side_by_side_table(res, extra, same, cells)])


def apply_overrides(doc: dict, overrides) -> dict:
    """Set ``(dotted key, YAML value)`` pairs (a bench's ``--set KEY=VALUE``) in a task mapping."""
    import yaml

    for key, value in overrides:
        d = doc
        *parents, last = key.split(".")
        for k in parents:
            d = d.setdefault(k, {})
        d[last] = yaml.safe_load(value)
    return doc
