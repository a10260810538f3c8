"""Does the report with every body and the interactive 3D view (issue 26) build in no more time
than before? ``wrenchplan report`` of one plan with the code of ``--before REV`` (a git
worktree) and with this tree, alternating, each in a fresh process.

    python bench/bench_report_view.py --before e733003 [--task tasks/bilateral_III.yaml] [--repeats 5]

The plan is solved once with this tree; both versions report that same folder (the results
format is the same). Writes ``bench/results/report_view.{json,md}``: wall time per run, the
medians and their ratio, the sizes of ``report.html`` and ``scene.glb``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from _common import RESULTS, provenance, publish  # noqa: E402


def cli(src: Path, *argv) -> float:
    env = dict(os.environ, PYTHONPATH=str(src))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-P", "-c", "from wrenchplan.cli.main import main; main()", "-q", *argv],
                   cwd=src, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def markdown(res: dict) -> str:
    b, a = res["before"], res["after"]
    return "\n".join([
        f"### report of {res['task']}: {res['before_rev'][:10]} vs this tree (median of {res['repeats']}, alternating)",
        "", f"Load average {res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end.", "",
        "| code | median [s] | runs [s] | report.html [kB] | scene.glb [kB] |", "|---|---|---|---|---|",
        f"| before | {b['median_s']:.2f} | {', '.join(f'{x:.2f}' for x in b['runs_s'])} | {b['html_kB']:.0f} | "
        f"{b['glb_kB']:.0f} |",
        f"| after | {a['median_s']:.2f} | {', '.join(f'{x:.2f}' for x in a['runs_s'])} | {a['html_kB']:.0f} | "
        f"{a['glb_kB']:.0f} |",
        "", f"after / before: {res['ratio']:.2f}"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True)
    ap.add_argument("--task", default="tasks/bilateral_III.yaml")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(RESULTS / "report_view.json"))
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="wrenchplan-report-view-"))
    tree = work / "before-src"
    subprocess.run(["git", "worktree", "add", "--detach", "--force", str(tree), args.before], cwd=ROOT, check=True,
                   capture_output=True)
    try:
        rev = subprocess.run(["git", "rev-parse", args.before], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        plan = work / "plan"
        cli(ROOT, "solve", str(ROOT / args.task), "--out", str(plan))
        res = {"provenance": provenance(), "benchmark": "report_view", "task": args.task, "before_rev": rev,
               "repeats": args.repeats, "loadavg_start": os.getloadavg()}
        runs = {"before": [], "after": []}
        for _ in range(args.repeats):
            for side, src in (("before", tree), ("after", ROOT)):
                runs[side].append(cli(src, "report", str(plan), "--out", str(work / side), "--overwrite"))
        for side in runs:
            res[side] = {"runs_s": runs[side], "median_s": statistics.median(runs[side]),
                         "html_kB": (work / side / "report.html").stat().st_size / 1e3,
                         "glb_kB": (work / side / "scene.glb").stat().st_size / 1e3}
        res["ratio"] = res["after"]["median_s"] / res["before"]["median_s"]
        res["loadavg_end"] = os.getloadavg()
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, capture_output=True)
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=1))
    return publish(out, markdown(res))


if __name__ == "__main__":
    sys.exit(main())
