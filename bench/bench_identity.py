"""Are the shipped results the same to the bit as at another commit? (issue 22: moves and
refactorings keep every number.)

    python bench/bench_identity.py --before 8df60dc [--keep /tmp/identity]

Runs the shipped work twice, once with the code of ``--before`` (a ``git worktree`` of that
commit) and once with this tree, each through the CLI in its own process:

* ``solve`` every ``tasks/*.yaml``, ``tasks/extra/*.yaml``, ``tasks/mast/*.yaml`` (``--json``);
* ``verify --simulate`` every plan folder that was written;
* ``simulate`` every ``scenarios/*.yaml``; ``modes robots/mast_iiwa.yaml``.

Then compares, file by file: the JSON records (``solution.json``, ``verify.json``,
``summary.json``, the ``--json`` stdout) with the wall-time and path fields left out, every
array of the time series (``timeseries.npz``, ``timeseries.nc``, ``modes.nc``) exactly, the
polytope meshes (``*.ply``) byte for byte, and the exit codes. Writes
``bench/results/identity.{json,md}``: one row per run, ``identical`` or the first differences.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from _common import RESULTS, provenance, publish  # noqa: E402

# fields that are wall times or the version: they differ between any two runs (paths are
# compared with each side's folders written <src> and <out>)
SKIP = {"timings", "wrenchplan_version", "seconds", "real_time_factor", "real_time_factor_cpu", "wall_s",
        "wall_time_s", "task_file", "robot_file", "original"}  # the last three: relative to the output folder


def shipped_runs(root: Path) -> list:
    """``(name, argv, output folder name)`` of every shipped run, in order (verify runs are
    added after their solve, when the plan folder exists)."""
    runs = []
    for pattern in ("tasks/*.yaml", "tasks/extra/*.yaml", "tasks/mast/*.yaml"):
        for t in sorted(root.glob(pattern)):
            runs.append((t.stem, ["solve", str(t.relative_to(root))], t.stem))
    for s in sorted(root.glob("scenarios/*.yaml")):
        runs.append((f"sim_{s.stem}", ["simulate", str(s.relative_to(root))], f"sim_{s.stem}"))
    runs.append(("modes", ["modes", "robots/mast_iiwa.yaml"], "modes"))
    return runs


def run_side(src: Path, out: Path) -> dict:
    """Every shipped run with the code in ``src`` (its own tasks and robots), outputs in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONPATH=str(src))
    exits = {}

    def cli(name, argv):
        cmd = [sys.executable, "-P", "-c", "from wrenchplan.cli.main import main; main()", "-q", *argv, "--json"]
        with open(out / f"{name}.stdout", "w") as so, open(out / f"{name}.stderr", "w") as se:
            exits[name] = subprocess.run(cmd, cwd=src, env=env, stdout=so, stderr=se).returncode

    for name, argv, folder in shipped_runs(src):
        cli(name, [*argv, "--out", str(out / folder)])
        if argv[0] == "solve" and (out / folder / "solution.json").is_file():
            cli(f"{name}.verify", ["verify", str(out / folder), "--simulate"])
    return exits


def strip(x, places=()):
    """``x`` without the :data:`SKIP` fields, each side's source and output folder in its
    strings written ``<src>`` and ``<out>`` (``places``: ``(path, token)`` pairs)."""
    if isinstance(x, dict):
        return {k: strip(v, places) for k, v in x.items() if k not in SKIP}
    if isinstance(x, list):
        return [strip(v, places) for v in x]
    if isinstance(x, str):
        for path, token in sorted(places, key=lambda pt: -len(pt[0])):  # the longer folder first
            x = x.replace(path, token)
    return x


def _first_difference(a, b, path=""):
    if type(a) is not type(b):
        return f"{path or '/'}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return f"{path}/{k}: only in {'before' if k in a else 'after'}"
            d = _first_difference(a[k], b[k], f"{path}/{k}")
            if d:
                return d
        if list(a) != list(b):
            return f"{path or '/'}: key order"
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} vs {len(b)}"
        for i, (u, v) in enumerate(zip(a, b)):
            d = _first_difference(u, v, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} vs {b!r}"


def compare_file(a: Path, b: Path, places_a=(), places_b=()):
    """``None`` when equal, else the first difference (text); ``places_*``: each side's folders
    (:func:`strip`)."""
    if a.suffix == ".json" or a.name.endswith(".stdout"):
        try:
            ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
        except json.JSONDecodeError:
            return None if a.read_bytes() == b.read_bytes() else "text differs"
        return _first_difference(strip(ja, places_a), strip(jb, places_b))
    if a.suffix == ".npz":
        import numpy as np

        za, zb = np.load(a), np.load(b)
        if sorted(za.files) != sorted(zb.files):
            return f"arrays {sorted(za.files)} vs {sorted(zb.files)}"
        for k in za.files:
            if za[k].shape != zb[k].shape or not np.array_equal(za[k], zb[k], equal_nan=True):
                return f"array {k} differs"
        return None
    if a.suffix == ".nc":
        import xarray as xr

        with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
            da, db = da.load(), db.load()
            if set(da.variables) != set(db.variables):
                return f"variables {sorted(da.variables)} vs {sorted(db.variables)}"
            for k in da.variables:
                if not da[k].equals(db[k]):
                    return f"variable {k} differs"
            attrs = _first_difference(strip(dict(da.attrs), places_a), strip(dict(db.attrs), places_b))
            if attrs:
                return f"attributes: {attrs}"
        return None
    return None if a.read_bytes() == b.read_bytes() else "bytes differ"


COMPARED = (".json", ".npz", ".nc", ".ply", ".stdout")


def compare_sides(before: Path, after: Path, exits_before: dict, exits_after: dict, src_before: Path = None,
                  src_after: Path = None) -> list:
    """One row per run: same exit code, same files, same contents (:func:`compare_file`)."""
    places_a = tuple((str(p), t) for p, t in ((before, "<out>"), (src_before, "<src>")) if p is not None)
    places_b = tuple((str(p), t) for p, t in ((after, "<out>"), (src_after, "<src>")) if p is not None)
    rows = []
    for name in exits_before.keys() | exits_after.keys():
        ea, eb = exits_before.get(name), exits_after.get(name)
        folder = name.replace(".verify", "") + ("/verify" if name.endswith(".verify") else "")
        files_a = {p.relative_to(before) for p in (before / folder).rglob("*") if p.suffix in COMPARED} \
            if (before / folder).is_dir() else set()
        files_b = {p.relative_to(after) for p in (after / folder).rglob("*") if p.suffix in COMPARED} \
            if (after / folder).is_dir() else set()
        if not name.endswith(".verify"):  # a solve folder holds its verify/ folder: compared on the verify row
            files_a = {f for f in files_a if "verify" not in f.parts}
            files_b = {f for f in files_b if "verify" not in f.parts}
        files_a.add(Path(f"{name}.stdout"))
        files_b.add(Path(f"{name}.stdout"))
        diffs = [] if ea == eb else [f"exit {ea} vs {eb}"]
        diffs += [f"{f}: only {'before' if f in files_a else 'after'}" for f in sorted(files_a ^ files_b)]
        for f in sorted(files_a & files_b):
            d = compare_file(before / f, after / f, places_a, places_b)
            if d:
                diffs.append(f"{f}: {d}")
        rows.append({"run": name, "exit": eb, "files": len(files_a & files_b), "identical": not diffs,
                     "differences": diffs[:5]})
    return sorted(rows, key=lambda r: r["run"])


def markdown(res: dict) -> str:
    lines = [f"### Shipped results against {res['before'][:10]} (bit for bit)", "",
             f"{res['identical']} of {len(res['rows'])} runs identical; {res['files']} files compared "
             f"(JSON without wall times and paths, time series arrays exactly, meshes byte for byte).", "",
             "| run | exit | files | identical | first differences |", "|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['run']} | {r['exit']} | {r['files']} | {'yes' if r['identical'] else 'no'} | "
                     f"{'; '.join(r['differences']) or ''} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="the commit to compare with")
    ap.add_argument("--keep", default=None, help="keep both sides' outputs in this folder")
    ap.add_argument("--out", default=str(RESULTS / "identity.json"))
    args = ap.parse_args(argv)
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="wrenchplan-identity-"))
    tree = work / "before-src"
    subprocess.run(["git", "worktree", "add", "--detach", "--force", str(tree), args.before], cwd=ROOT, check=True,
                   capture_output=True)
    try:
        rev = subprocess.run(["git", "rev-parse", args.before], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        t0 = time.perf_counter()
        with ThreadPoolExecutor(2) as pool:  # the two sides side by side, one process each
            fb = pool.submit(run_side, tree, work / "before")
            fa = pool.submit(run_side, ROOT, work / "after")
            exits_before, exits_after = fb.result(), fa.result()
        rows = compare_sides(work / "before", work / "after", exits_before, exits_after, tree, ROOT)
        res = {"provenance": provenance(), "benchmark": "identity", "before": rev, "rows": rows,
               "identical": sum(r["identical"] for r in rows), "files": sum(r["files"] for r in rows),
               "wall_s": time.perf_counter() - t0}
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, capture_output=True)
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=1))
    publish(out, markdown(res))
    return 0 if res["identical"] == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
