"""Shared bits of the benchmark scripts: paths and run provenance."""

from __future__ import annotations

import subprocess
from pathlib import Path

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
    """Write the markdown summary beside ``out`` (the JSON file) and print it."""
    out.with_suffix(".md").write_text(md + "\n")
    print(md)
    print(f"\nwritten {out}")
    return 0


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
