"""Benchmark of issue 11: ``solve`` per reference task, old code and new code in one run.

For every reference task (and the impossible task ``tasks/extra/impossible_wrist.yaml``):

* ``solve_task`` timed in-process (task and model read first, not timed), ``--repeats``
  runs, median and range, per stage (``Plan.timings``), with verdict, min slack, rounds
  and evaluations;
* ``wrenchplan solve TASK --out DIR`` end to end (a fresh interpreter: imports, solve,
  meshes, solution.json), ``--cli-repeats`` runs, median; beside it, for this tree, the
  import floor (a fresh interpreter importing what the solve needs) and the same command
  run through a warm ``wrenchplan serve`` (``WRENCHPLAN_SERVER``; started once per bench run
  before the first task, so its own start-up is not timed).

Both for *today's code* (a read-only checkout of commit 311ddaa, ``--old``, default
``/work/baseline``; create one with ``git worktree add /work/baseline 311ddaa``) and for
this tree, each in its own subprocess with its root first on ``sys.path``, task by task
and alternating (old, new), so that both see the same machine load: the ratio is the
same-run speed-up. The load average is recorded at start and end. Thesis Tables 3.2/3.3:
19-127 s per task. Goal (issue 11): median ``solve_task`` < 1 s, ``wrenchplan solve``
< 1.5 s on this 2-core machine.

Usage::

    python bench/bench_solve.py [--repeats 3] [--cli-repeats 2] [--old /work/baseline] [--tasks bilateral_I,friction_II]
    python bench/bench_solve.py --set solver.coordinates=chart --out bench/results/solve_chart.json

Writes ``bench/results/solve.json`` (after every task) and ``solve.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

from _common import RESULTS, ROOT, apply_overrides, provenance, publish  # noqa: E402
from doc_tables import solve_new_only_table  # noqa: E402

REFERENCE = ("bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III")
IMPOSSIBLE = "extra/impossible_wrist"
STAGES = ("ik", "config", "stiffness", "check", "unoptimized", "total")

# in-process worker: argv = root task_path repeats; prints one JSON line
WORKER = r"""
import json, sys, time
root, task_path, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
sys.path.insert(0, root)
from pathlib import Path
try:  # this code base
    from wrenchplan.solve.algorithm import solve_task
    from wrenchplan.api import load_task as load_task_and_model
except ImportError:  # the code of commit 311ddaa
    from wrenchplan.solve import solve_task
    from wrenchplan.check import load_task_and_model
task, model = load_task_and_model(Path(task_path))
runs = []
for _ in range(repeats):
    t0 = time.perf_counter()
    plan = solve_task(task, model)
    wall = time.perf_counter() - t0
    chk = plan.optimized.analysis.check
    ev = getattr(plan, "evaluations", None) or {}
    rounds = getattr(plan, "rounds", ())
    runs.append({"wall_s": wall, "timings": dict(plan.timings), "feasible": bool(plan.feasible),
                 "min_slack": chk.min_slack, "binding": chk.binding, "rounds": len(rounds),
                 "config_evaluations": ev.get("config", plan.config.cobyla.evaluations),
                 "stiffness_evaluations": ev.get("stiffness", plan.stiffness.evaluations)})
reason = None
if not runs[-1]["feasible"]:
    try:  # the new code's sound bound, where it applies
        from wrenchplan.solve.bounds import tool_joint_bound
        b = tool_joint_bound(model, task)
        r = None if b is None else b.infeasibility()
        reason = None if r is None else r.message
    except ImportError:
        pass
print(json.dumps({"runs": runs, "reason": reason}))
"""

CLI = "import sys; sys.path.insert(0, sys.argv.pop(1)); from wrenchplan.cli.main import main; sys.exit(main())"
#: what `wrenchplan solve` imports before it solves (its libraries, no solve): the floor of its time
FLOOR = "import sys; sys.path.insert(0, sys.argv.pop(1)); import wrenchplan.cli.main, wrenchplan.api, trimesh"


def in_process(root: Path, task_path: Path, repeats: int) -> dict:
    out = subprocess.run([sys.executable, "-c", WORKER, str(root), str(task_path), str(repeats)],
                         capture_output=True, text=True, cwd=str(root))
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}"}
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    runs = doc["runs"]
    wall = [r["wall_s"] for r in runs]
    first = runs[0]
    return {
        "wall": {"median_s": statistics.median(wall), "min_s": min(wall), "max_s": max(wall)},
        "stages": {k: statistics.median(r["timings"].get(k, 0.0) for r in runs) for k in STAGES},
        "feasible": first["feasible"], "min_slack": first["min_slack"], "binding": first["binding"],
        "rounds": first["rounds"], "config_evaluations": first["config_evaluations"],
        "stiffness_evaluations": first["stiffness_evaluations"],
        "reason": doc.get("reason"),
        "deterministic": all(r["feasible"] == first["feasible"] and r["min_slack"] == first["min_slack"] for r in runs),
        "runs": runs,
    }


def _cli_runs(root: Path, task_path: Path, repeats: int, env: Optional[dict] = None):
    times, codes = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", CLI, str(root), "-q", "solve", str(task_path), "--out",
                                  str(Path(tmp) / "plan")], capture_output=True, text=True, cwd=str(root), env=env)
            times.append(time.perf_counter() - t0)
            codes.append(out.returncode)
            if env is not None and "running here" in out.stderr:
                raise RuntimeError(f"the bench's server did not run the solve: {out.stderr.strip()}")
    return times, codes


def _spread(times, codes) -> dict:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times), "exit_codes": codes}


def end_to_end(root: Path, task_path: Path, repeats: int, floor: bool = False, server: Optional[Path] = None) -> dict:
    res = _spread(*_cli_runs(root, task_path, repeats))
    if server is not None:  # the same command through the warm server
        res["served"] = _spread(*_cli_runs(root, task_path, repeats, env=dict(os.environ, WRENCHPLAN_SERVER=str(server))))
    if floor:  # a fresh interpreter importing what the solve needs, beside the CLI runs
        floors = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", FLOOR, str(root)], capture_output=True, cwd=str(root), check=True)
            floors.append(time.perf_counter() - t0)
        res["import_floor_s"] = statistics.median(floors)
    return res


def _copy_for(root: Path, task_file: Path, overrides=()) -> Path:
    """``task_file`` with its ``robot:`` resolved in ``root`` and the ``overrides``
    (``(dotted key, value)``) applied (written to a temporary file)."""
    import yaml

    doc = yaml.safe_load(task_file.read_text())
    robot = (task_file.parent / doc["robot"]).resolve().relative_to(ROOT)
    doc["robot"] = str(root / robot)
    apply_overrides(doc, overrides)
    out = Path(tempfile.mkdtemp()) / task_file.name
    out.write_text(yaml.safe_dump(doc))
    return out


@contextlib.contextmanager
def warm_server(root: Path):
    """A ``wrenchplan serve`` of ``root`` in a temporary folder (None if ``root`` has none)."""
    if not (root / "wrenchplan" / "cli" / "server.py").is_file():
        yield None
        return
    with tempfile.TemporaryDirectory(prefix="wp-bench-") as tmp:
        folder = Path(tmp) / "srv"
        proc = subprocess.Popen([sys.executable, "-c", CLI, str(root), "serve", "--folder", str(folder)],
                                cwd=str(root), stderr=subprocess.DEVNULL)
        try:
            while not (folder / "server.sock").exists():
                if proc.poll() is not None:
                    raise RuntimeError(f"wrenchplan serve exited with {proc.returncode}")
                time.sleep(0.1)
            yield folder
        finally:
            proc.send_signal(signal.SIGINT)
            proc.wait(timeout=60)


def bench_task(name: str, old: Optional[Path], repeats: int, cli_repeats: int, old_repeats: int, overrides=(),
               server: Optional[Path] = None) -> dict:
    row = {"task": name, "loadavg_before": os.getloadavg()}
    sides = (("new", ROOT, repeats),) if old is None else (("old", old, old_repeats), ("new", ROOT, repeats))
    for label, root, rep in sides:
        path = root / "tasks" / f"{name}.yaml"
        if label == "new" and overrides:  # this tree with the --set options
            path = _copy_for(root, ROOT / "tasks" / f"{name}.yaml", overrides)
        elif not path.is_file():  # a task the old tree lacks: this tree's file with the old tree's robot
            path = _copy_for(root, ROOT / "tasks" / f"{name}.yaml")
        row[label] = in_process(root, path, rep)
        row[label]["cli"] = end_to_end(root, path, cli_repeats, floor=label == "new",
                                       server=server if label == "new" else None)
        w = row[label].get("wall", {}).get("median_s", float("nan"))
        print(f"{name} [{label}]: solve_task {w:.2f} s, wrenchplan solve {row[label]['cli']['median_s']:.2f} s, "
              f"{row[label].get('feasible')} min slack {row[label].get('min_slack')}", file=sys.stderr, flush=True)
    if old is not None and "wall" in row["old"] and "wall" in row["new"]:
        row["speedup_solve_task"] = row["old"]["wall"]["median_s"] / row["new"]["wall"]["median_s"]
    if old is not None:
        row["speedup_cli"] = row["old"]["cli"]["median_s"] / row["new"]["cli"]["median_s"]
    row["loadavg_after"] = os.getloadavg()
    return row


def _cell(side: dict) -> str:
    if "error" in side:
        return "error: " + side["error"][:60]
    b = side["binding"]
    verdict = "feasible" if side["feasible"] else "INFEASIBLE"
    return (f"{side['wall']['median_s']:.2f} ({side['wall']['min_s']:.2f}-{side['wall']['max_s']:.2f}) | "
            f"{side['cli']['median_s']:.2f} | {verdict}, {side['min_slack']:.3f} {b['unit']} ({b['constraint']}) | "
            f"{side['rounds']} / {side['config_evaluations']} / {side['stiffness_evaluations']}")


def new_only_markdown(res: dict) -> str:
    lines = [f"### solve: the new code alone (`--new-only`), median of {res['repeats']} runs", "",
             f"Load average {res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end. Goal: < 1 s / < 1.5 s.", "",
             *solve_new_only_table(res)]  # the docs' table (bench/doc_tables.py)
    return "\n".join(lines)


def summary_markdown(res: dict) -> str:
    if res.get("new_only"):
        return new_only_markdown(res)
    lines = [
        "### solve: today's code (311ddaa) and the new code, same run"
        + (" (new code with " + ", ".join(f"`{k}: {v}`" for k, v in res.get("new_options", {}).items()) + ")"
           if res.get("new_options") else ""),
        "",
        f"`solve_task` median of {res['repeats']} runs (new) / {res['old_repeats']} (old), min-max in brackets; "
        f"`wrenchplan solve` end to end (fresh interpreter, meshes and solution.json written), median of "
        f"{res['cli_repeats']}. {res['cpus']} CPUs shared with other jobs: load average "
        f"{res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end (times inflated; the ratios are "
        "the same-run speed-up). Thesis (Tables 3.2/3.3): 19-127 s per task. Goal: < 1 s / < 1.5 s.",
        "",
        "| task | old solve_task [s] | old CLI [s] | old verdict, min slack | old rounds / config / stiffness evals "
        "| new solve_task [s] | new CLI [s] | new verdict, min slack | new rounds / config / stiffness evals "
        "| speed-up solve_task | speed-up CLI |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in res["tasks"]:
        su = t.get("speedup_solve_task")
        lines.append(f"| {t['task']} | {_cell(t['old'])} | {_cell(t['new'])} | "
                     f"{'-' if su is None else f'{su:.1f}x'} | {t['speedup_cli']:.1f}x |")
    new = [t["new"]["wall"]["median_s"] for t in res["tasks"] if t["task"] in REFERENCE and "wall" in t["new"]]
    if new:
        lines += ["", f"New code, reference tasks: median solve_task {statistics.median(new):.2f} s "
                      f"(max {max(new):.2f} s) at load {res['loadavg_end'][0]:.1f}."]
    lines += ["", "Cost per evaluation (stage time / COBYLA evaluations, median run; the config stage's includes the "
                  "projection, the capacity term and the stage set-up):", "",
              "| task | old config [µs/eval] | new config [µs/eval] | old stiffness [µs/eval] | new stiffness [µs/eval] |",
              "|---|---|---|---|---|"]
    for t in res["tasks"]:
        cells = []
        for stage in ("config", "stiffness"):
            for side in ("old", "new"):
                d = t[side]
                n = d.get(f"{stage}_evaluations") or 0
                cells.append(f"{1e6 * d['stages'][stage] / n:.0f}" if n and "stages" in d else "-")
        lines.append(f"| {t['task']} | {cells[0]} | {cells[1]} | {cells[2]} | {cells[3]} |")
    floors = [(t["task"], t["new"]["cli"]) for t in res["tasks"] if "import_floor_s" in t["new"]["cli"]]
    if floors:
        lines += ["", "`wrenchplan solve` (new code) against its import floor (a fresh interpreter importing "
                      "`wrenchplan.cli.main`, `wrenchplan.api` and trimesh, nothing solved), same run:", "",
                  "| task | CLI [s] | import floor [s] | CLI minus floor [s] | CLI via warm server [s] |",
                  "|---|---|---|---|---|"]
        lines += [f"| {name} | {c['median_s']:.2f} | {c['import_floor_s']:.2f} | {c['median_s'] - c['import_floor_s']:.2f} "
                  f"| {c.get('served', {}).get('median_s', float('nan')):.2f} |" for name, c in floors]
    for t in res["tasks"]:
        if t["new"].get("reason"):
            lines += ["", f"{t['task']} (new code): {t['new']['reason']}."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="solve time per reference task, old and new code side by side")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--old-repeats", type=int, default=1)
    ap.add_argument("--cli-repeats", type=int, default=2)
    ap.add_argument("--old", default="/work/baseline", help="checkout of today's code (commit 311ddaa)")
    ap.add_argument("--new-only", action="store_true", help="time this tree only (no old checkout needed)")
    ap.add_argument("--tasks", default="", help="comma list (default: the six reference tasks and the impossible one)")
    ap.add_argument("--out", default=str(RESULTS / "solve.json"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="task-file option for the new code only, e.g. solver.coordinates=chart (repeatable)")
    args = ap.parse_args(argv)
    overrides = [tuple(kv.split("=", 1)) for kv in args.set]
    names = [n.strip() for n in args.tasks.split(",") if n.strip()] or list(REFERENCE) + [IMPOSSIBLE]
    old, old_head = None, None
    if not args.new_only:
        old = Path(args.old)
        if not (old / "wrenchplan" / "solve.py").is_file():
            ap.error(f"no old checkout at {old} (git worktree add {old} 311ddaa)")
        old_head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=old, capture_output=True, text=True).stdout.strip()
    res = {"provenance": provenance(), "old_commit": old_head, "benchmark": "solve", "python": platform.python_version(),
           "cpus": os.cpu_count(), "repeats": args.repeats, "old_repeats": args.old_repeats,
           "cli_repeats": args.cli_repeats, "loadavg_start": os.getloadavg(), "thesis_s": [19, 127],
           "new_options": dict(overrides), "new_only": bool(args.new_only), "tasks": []}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with warm_server(ROOT) as server:
        for name in names:
            res["tasks"].append(bench_task(name, old, args.repeats, args.cli_repeats, args.old_repeats, overrides,
                                           server=server))
            res["loadavg_end"] = os.getloadavg()
            out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, summary_markdown(res))


if __name__ == "__main__":
    sys.exit(main())
