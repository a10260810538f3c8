"""What diagnosing an unreachable task costs (issue 21): the solve up to its "unreachable"
answer, and the diagnosis's own share (the extra IK runs and the reach sampling), per cause
class, median of ``--repeats``. Goal: the diagnosis adds < 2 s.

    python bench/bench_diagnosis.py --repeats 3   # -> bench/results/diagnosis.{json,md}
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, ROOT, provenance, publish  # noqa: E402
from doc_tables import diagnosis_table  # noqa: E402

from wrenchplan.solve.algorithm import solve_task  # noqa: E402
from wrenchplan.errors import UnreachableError  # noqa: E402
from wrenchplan.api import load_task as load_task_and_model  # noqa: E402

PANDA = ROOT / "robots" / "dual_panda.yaml"
BILATERAL_I = ROOT / "tasks" / "bilateral_I.yaml"


def cases(tmp: Path) -> dict:
    """``{name: task file}``: one unreachable task per cause class."""
    def task(name, base=BILATERAL_I, robot=PANDA, **top):
        data = yaml.safe_load(base.read_text())
        data.update(name=name, robot=str(robot))
        for key, value in top.items():  # task__position=...: data["task"]["position"]
            if "__" in key:
                section, sub = key.split("__", 1)
                data.setdefault(section, {})[sub] = value
            else:
                data[key] = value
        path = tmp / f"{name}.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    spec = yaml.safe_load(PANDA.read_text())
    spec.update(name="flange", urdf=str(ROOT / "robots" / "dual_panda.urdf"), support_frame="left_flange",
                frames=[{"name": "left_flange", "parent": "left_panda_link8"}])
    (tmp / "flange_robot.yaml").write_text(yaml.safe_dump(spec))
    mast = ROOT / "tasks" / "mast" / "friction_wall.yaml"
    return {
        "units (dual Panda, mm)": task("mm", task__position=[800.0, 0.0, 1600.0]),
        "reach (dual Panda)": task("far", task__position=[1.6, 0.0, 1.6]),
        "joint limit (tiny)": task("limit", ROOT / "tests" / "data" / "tiny_task.yaml", ROOT / "robots" / "tiny.yaml",
                                   task__position=[0.2, 0.9, 0.5]),
        "obstacle (dual Panda)": task("pillar", environment=[{"type": "box", "name": "pillar", "center": [0.62, 0, 1.6],
                                                               "half_extents": [0.05, 0.3, 0.3]}]),
        "tool frame in its hand (dual Panda)": task("flange", robot=tmp / "flange_robot.yaml"),
        "reach (mast, 28 DoF)": task("mast_far", mast, ROOT / "robots" / "mast_iiwa.yaml",
                                     task__position=[2.5, 0.0, 10.6]),
    }


def bench_case(path: Path, repeats: int) -> dict:
    task, model = load_task_and_model(path)
    totals, diag = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        try:
            solve_task(task, model, fork=False, unoptimized=False)
            raise RuntimeError(f"{path.name}: solved, not unreachable")
        except UnreachableError as exc:
            totals.append(time.perf_counter() - t0)
            diag.append(exc.diagnosis.seconds)
            causes = [(c.kind, c.key) for c in exc.diagnosis.causes]
    return {"task": path.stem, "solve_to_unreachable_s": statistics.median(totals),
            "diagnosis_s": statistics.median(diag), "diagnosis_max_s": max(diag), "causes": causes}


def summary_markdown(res: dict) -> str:
    """The table is the docs' one (``doc_tables.diagnosis_table``)."""
    return "\n".join([f"### Diagnosing an unreachable task (median of {res['repeats']}; load "
                      f"{res['loadavg_start'][0]:.1f}-{res['loadavg_end'][0]:.1f})", "", *diagnosis_table(res)])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(RESULTS / "diagnosis.json"))
    args = ap.parse_args(argv)
    res = {"provenance": provenance(), "benchmark": "diagnosis", "cpus": os.cpu_count(), "repeats": args.repeats,
           "loadavg_start": os.getloadavg(), "cases": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name, path in cases(Path(tmp)).items():
            res["cases"][name] = bench_case(path, args.repeats)
    res["loadavg_end"] = os.getloadavg()
    out = Path(args.out)
    out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, summary_markdown(res))


if __name__ == "__main__":
    sys.exit(main())
