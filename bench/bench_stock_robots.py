"""Stock robots from example-robot-data, written only as YAML (issue 21): six robot/task
combinations (four arm types besides the Panda: UR5, UR10, xArm7, Z1; two mixed pairs), each arm
mounted twice or paired on a declared elastic base, with bare flanges as contact frames and no
hand-written collision pairs. Each task (``tasks/stock/*_wall.yaml``) is run as a user runs it,
``wrenchplan solve TASK --verify --json`` in a fresh process, and the answer is printed with its
cause. A bare-flange task answered with the tool-frame cause is followed by its corrected variant
(``*_tool_wall.yaml``: the frame moved out by the offset the answer gives), and a plan that fails
the simulation is verified again with a finer step (``wrenchplan verify DIR --simulate --dt``),
with the explicit step's stability number ``dt * lambda_max(M^-1 B)`` of the damping the
simulation applies (joint damping of the controller + the contact dampers), which says why.

    python bench/bench_stock_robots.py          # -> bench/results/stock_robots.{json,md}, ~2-3 min
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, ROOT, provenance, publish  # noqa: E402

TASKS = ROOT / "tasks" / "stock"
# (combination, arms and how their collision pairs are set, bare task, corrected variant)
COMBINATIONS = [
    ("UR5 + UR5", "ur5_robot.urdf twice; pairs automatic", "dual_ur5_wall", "dual_ur5_tool_wall"),
    ("UR10 + UR10", "ur10_robot.urdf twice; pairs automatic", "dual_ur10_wall", "dual_ur10_tool_wall"),
    ("xArm7 + xArm7", "xarm7.urdf twice; pairs automatic", "dual_xarm7_wall", "dual_xarm7_tool_wall"),
    ("Z1 + Z1", "z1.urdf twice (gripper removed); pairs automatic", "dual_z1_wall", "dual_z1_tool_wall"),
    ("UR5 + Panda", "mixed; per-mount SRDFs (ur5.srdf, panda.srdf)", "ur5_panda_wall", "ur5_panda_tool_wall"),
    ("UR10 + xArm7", "mixed; pairs automatic", "ur10_xarm7_wall", "ur10_xarm7_tool_wall"),
]
FINE_DT = 3e-4  # [s] the re-verification step of a plan that fails the 1 ms simulation


def run(cmd: list) -> tuple:
    """``(exit code, parsed --json stdout or None, stderr, wall time [s])`` of a fresh wrenchplan process."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    try:
        out = json.loads(proc.stdout)
    except json.JSONDecodeError:
        out = None
    return proc.returncode, out, proc.stderr.strip(), wall


def robot_facts(task_path: Path) -> dict:
    """What ``wrenchplan robot SPEC`` reports on the task's robot: the frames, the pair classes
    in use, the tool-frame warnings (with the offset they advise)."""
    from wrenchplan.collision.spec_model import collision_summary
    from wrenchplan.api import load_task as load_task_and_model

    _, model = load_task_and_model(task_path)
    s = collision_summary(model)
    return {"robot": model.spec.name, "support_frame": model.spec.support_frame, "task_frame": model.spec.task_frame,
            "pairs_in_use": s.in_use, "declared_pairs": len(s.declared),
            "classes": s.setup.counts() if s.setup is not None else {},
            "tool_frame_warnings": [{"frame": w.frame, "link": w.link, "offset_mm": w.offset_mm}
                                    for w in s.tool_frames]}


def damping_stability(folder: Path, dt: float = 1e-3) -> dict:
    """``dt * lambda_max(M^-1 B)`` at the plan's ``q*``: ``B`` the controller's joint damping
    ``B_a`` plus the support and wall dampers (``J^T b J``, the defaults of ``verify``), ``M`` the
    joint-space inertia. The simulation applies these forces explicitly (zero-order hold per step),
    which is stable only below about 2."""
    import pinocchio as pin

    from wrenchplan.io.plan_file import load_plan
    from wrenchplan.verification.contact_model import ContactParams
    from wrenchplan.verification.controller import ControllerGains, joint_damping

    plan = load_plan(folder)
    m, state = plan.model, plan.state()
    M = pin.crba(m.model, m.data, state.q)
    M = np.triu(M) + np.triu(M, 1).T
    Minv = np.linalg.inv(M)
    B_joint = np.zeros((m.nv, m.nv))
    B_joint[np.ix_(m.act_idx, m.act_idx)] = joint_damping(m, state.q, state.K_a, ControllerGains().damping_ratio)
    pin.computeJointJacobians(m.model, m.data, state.q)
    pin.updateFramePlacements(m.model, m.data)
    B_contact = np.zeros((m.nv, m.nv))
    for frame in (m.support_frame, m.task_frame):
        J = pin.getFrameJacobian(m.model, m.data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        B_contact += ContactParams().damping * J.T @ J

    def lam(B):
        return float(np.max(np.real(np.linalg.eigvals(Minv @ B))))
    return {"dt": dt, "joint": dt * lam(B_joint), "contact": dt * lam(B_contact),
            "total": dt * lam(B_joint + B_contact)}


def solve_case(task: str, tmp: Path) -> dict:
    path = TASKS / f"{task}.yaml"
    out = tmp / task
    rc, res, err, wall = run(["wrenchplan", "-q", "solve", str(path), "--verify", "--json", "--out", str(out)])
    rec = {"task": f"tasks/stock/{task}.yaml", "exit_code": rc, "wall_s": wall, **robot_facts(path)}
    if res is None:
        last = err.splitlines()[-1] if err else ""
        rec.update(status="error", causes=[{"kind": "error", "key": "", "message": last}])
        return rec
    v = res["verdict"]
    rec.update(status=v["status"], reasons=v.get("reasons", []), notes=v.get("notes", []))
    if v["status"] == "unreachable":
        rec["causes"] = [{"kind": c["kind"], "key": c["key"], "message": c["message"],
                          "offset_mm": (1e3 * c["numbers"]["offset"] if "offset" in c.get("numbers", {}) else None)}
                         for c in res.get("causes", [])]
        diag = json.loads((out / "unreachable.json").read_text())["diagnosis"]
        rec.update(diagnosis_s=diag["seconds"], best_errors=diag["errors"])
        return rec
    rec.update(min_slack=res["min_slack"], binding=res["binding"], timings=res["timings"],
               clearance=(v.get("clearance") or {}).get("summary", ""))
    dyn = v.get("dynamic") or {}
    rec["simulation"] = {"passed": dyn.get("passed"), "diverged": dyn.get("diverged"),
                         "peak_torque_utilization": dyn.get("peak_torque_utilization"),
                         "max_slip_mm": dyn.get("max_slip_mm"), "failures": dyn.get("failures", []),
                         "max_contact_force_N": dyn.get("max_contact_force", dyn.get("max_contact_force_N"))}
    rec["stability"] = damping_stability(out)
    if v["status"] == "fails-simulation":  # the cause named, then the same plan at a finer step
        rc2, res2, err2, wall2 = run(["wrenchplan", "-q", "verify", str(out), "--simulate", "--dt", str(FINE_DT),
                                      "--json", "--out", str(tmp / f"{task}_fine")])
        rec["fine_step"] = {"dt": FINE_DT, "exit_code": rc2, "wall_s": wall2,
                            "status": res2["verdict"]["status"] if res2 else "error",
                            "reasons": res2["verdict"].get("reasons", []) if res2 else [err2],
                            "stability": damping_stability(out, FINE_DT)}
    return rec


def frame_offsets(task: str) -> dict:
    """The spec frames of the corrected variant's robot that sit on a flange: ``{frame: mm}``."""
    import yaml

    from wrenchplan.api import load_task as load_task_and_model

    _, model = load_task_and_model(TASKS / f"{task}.yaml")
    spec = yaml.safe_load(Path(model.spec.source).read_text()) if getattr(model.spec, "source", None) else {}
    return {f["name"]: round(1e3 * f.get("xyz", [0, 0, 0])[2]) for f in spec.get("frames", [])
            if f["name"] in (model.spec.support_frame, model.spec.task_frame)}


def _answer(rec: dict) -> str:
    s = rec["status"].upper()
    if rec["status"] in ("verified", "feasible", "infeasible", "fails-nonlinear", "fails-simulation"):
        b = rec["binding"]
        s += f" (min slack {rec['min_slack']:.2f} {b['unit']}, {b['constraint']})"
    return s


def _cause(rec: dict) -> str:
    if rec["status"] == "unreachable":
        out = []
        for c in rec["causes"]:
            m = re.search(r"move the frame (\S+) out along its z by >= (\d+) mm", c["message"])
            if c["key"] in ("support_frame", "task_frame") and m:
                first = c["message"].split(",")[0].split(" (")[0]
                out.append(f"`{c['key']}`: {first}; move {m.group(1)} out >= {m.group(2)} mm")
            else:
                out.append(f"`{c['key']}`: {c['message']}")
        return "; ".join(out)
    if rec["status"] == "verified":
        sim = rec["simulation"]
        return (f"{rec['clearance']}; simulated: peak torque use {sim['peak_torque_utilization']:.2f}, "
                f"slip {sim['max_slip_mm']:.2f} mm")
    text = "; ".join(rec.get("reasons", [])) or rec.get("causes", [{}])[0].get("message", "")
    if rec["status"] == "fails-simulation":
        st, fine = rec["stability"], rec["fine_step"]
        sim = rec["simulation"]
        text += (f" (peak support force {sim['max_contact_force_N']:.0f} N, peak torque use "
                 f"{sim['peak_torque_utilization']:.3g}); dt*lambda_max(M^-1 B) = "
                 f"{st['total']:.2f} at 1 ms (contact dampers {st['contact']:.2f}): the explicit 1 ms step is "
                 f"too coarse for this hand; `verify --simulate --dt {fine['dt']:g}` "
                 f"({fine['stability']['total']:.2f}): **{fine['status'].upper()}**")
    return text


def _tool_warn(rec: dict) -> str:
    w = rec["tool_frame_warnings"]
    return ", ".join(f"{x['frame']} >= {x['offset_mm']} mm" for x in w) if w else "none"


def _pairs(rec: dict) -> str:
    c = rec["classes"]
    classes = f"Always {c.get('Always', 0)}, Never {c.get('Never', 0)}, checked {c.get('checked', 0)}"
    if rec["pairs_in_use"] == "declared":
        return f"{rec['declared_pairs']} declared (SRDFs); classification: {classes}"
    return f"automatic: {classes}"


def markdown(res: dict) -> str:
    lines = [f"### Stock robots written only as YAML (load {res['loadavg_start'][0]:.1f}-{res['loadavg_end'][0]:.1f}, "
             f"{res['cpus']} CPUs; total {res['total_s']:.0f} s)", "",
             "Each row is `wrenchplan solve TASK --verify --json` in a fresh process (wall time including the "
             "1.0-1.9 s import floor and the closed-loop simulation of 13.5 s). Bare flanges, no hand-written pairs.",
             "",
             "| combination | task | contact frames | collision pairs (solve) | `wrenchplan robot` warns | answer "
             "| cause (what to change) / verification | wall [s] |",
             "|---|---|---|---|---|---|---|---|"]
    for combo in res["combinations"]:
        for which in ("bare", "corrected"):
            rec = combo[which]
            if rec is None:
                continue
            frames = f"{rec['support_frame']} / {rec['task_frame']}"
            if which == "corrected":
                frames += " (" + ", ".join(f"{n}: {mm} mm out" for n, mm in combo["offsets_used_mm"].items()) + ")"
            wall = f"{rec['wall_s']:.1f}" + (f" + {rec['fine_step']['wall_s']:.1f}" if "fine_step" in rec else "")
            pairs = _pairs(rec) if which == "bare" else "as above"
            label = combo["combination"] if which == "bare" else "(corrected)"
            lines.append(f"| {label} | `{Path(rec['task']).name}` | {frames} | {pairs} | {_tool_warn(rec)} | "
                         f"{_answer(rec)} | {_cause(rec)} | {wall} |")
    final = res["combinations"]
    corrected = [c["corrected"] for c in final if c["corrected"] is not None]
    ok = sum(1 for r in corrected if "verified" in (r["status"], r.get("fine_step", {}).get("status")))
    fine = sum(1 for r in corrected if "fine_step" in r)
    bare_tool = sum(1 for c in final if any(x["key"] in ("support_frame", "task_frame")
                                           for x in c["bare"].get("causes", [])))
    lines += ["", f"{len(final)} combinations: {bare_tool} bare-flange tasks answered `unreachable` with the "
              f"tool-frame cause (key `support_frame`/`task_frame`, the offset named); {ok} of {len(corrected)} "
              f"corrected variants verified ({fine} of them only at `--dt {FINE_DT:g}`). The diagnosis's own "
              f"time per unreachable answer: max {max(c['bare'].get('diagnosis_s', 0) for c in final):.2f} s "
              f"(the whole `solve` to its answer, fresh process: max {max(c['bare']['wall_s'] for c in final):.1f} s)."]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="comma-separated bare task stems (default: all)")
    ap.add_argument("--out", default=str(RESULTS / "stock_robots.json"))
    args = ap.parse_args(argv)
    only = {s.strip() for s in args.only.split(",") if s.strip()}
    res = {"provenance": provenance(), "benchmark": "stock_robots", "cpus": os.cpu_count(),
           "loadavg_start": os.getloadavg(), "fine_dt": FINE_DT, "combinations": []}
    t0 = time.perf_counter()
    out = Path(args.out)
    with tempfile.TemporaryDirectory(prefix="wrenchplan-stock-") as tmp:
        for combo, arms, bare, fixed in COMBINATIONS:
            if only and bare not in only:
                continue
            rec = {"combination": combo, "arms": arms, "bare": solve_case(bare, Path(tmp)), "corrected": None}
            print(f"{bare}: {rec['bare']['status']} ({rec['bare']['wall_s']:.1f} s)", file=sys.stderr)
            tool_cause = any(c["key"] in ("support_frame", "task_frame") for c in rec["bare"].get("causes", []))
            if tool_cause:
                rec["corrected"] = solve_case(fixed, Path(tmp))
                rec["offsets_used_mm"] = frame_offsets(fixed)
                rec["offsets_advised_mm"] = {c["key"]: c["offset_mm"] for c in rec["bare"]["causes"]
                                             if c.get("offset_mm") is not None}
                print(f"{fixed}: {rec['corrected']['status']} ({rec['corrected']['wall_s']:.1f} s)", file=sys.stderr)
            res["combinations"].append(rec)
            res["loadavg_end"] = os.getloadavg()
            res["total_s"] = time.perf_counter() - t0
            out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, markdown(res))


if __name__ == "__main__":
    sys.exit(main())
