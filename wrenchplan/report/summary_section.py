"""The report's summary: the plan at a glance, the solve stages, the plan in the layout of
thesis Tables 3.2/3.3 and the nominal state, every number from ``solution.json``."""

from __future__ import annotations

import numpy as np

from . import Heading, Paragraph, Table, fmt_num, fmt_vec


def stage_rows(rec: dict) -> list:
    t, e = rec.get("timings", {}), rec.get("evaluations", {})
    rows = [[f"time: {k}", f"{v:.2f} s"] for k, v in t.items()]
    rows += [[f"evaluations: {k}", str(v)] for k, v in e.items()]
    rows.append(["configuration optimization (3.33)", str(rec.get("config_optimization", {}).get("status", "n/a"))])
    rows.append(["stiffness optimization (3.34)", str(rec.get("stiffness_optimization", {}).get("status", "n/a"))])
    return rows


def wrench_unit(n: int) -> str:
    return "N, N m" if n == 6 else "N"


def stiffness_unit(rec: dict) -> str:
    return "N m/rad" if "N m" in rec["check"]["constraints"]["units"] else "N/m"


def thesis_tables(rec: dict) -> list:
    """The layout of thesis Tables 3.2/3.3 as two tables with real header rows: the task
    (xi_e^d, f_e*, df_e^i) and the results (time, xi_c, vec(K_a*))."""
    f0 = np.array(rec["f_e_nominal"], float)
    V = np.array(rec["wrench_vertices"], float)
    deltas = (V[1:] if rec.get("wrench_set_kind") == "simplex" else V) - f0
    K = np.array(rec["K_a"], float)
    vec = np.diag(K) if np.allclose(K, np.diag(np.diag(K))) else K.ravel()
    u = wrench_unit(len(f0))
    task = Table("thesis", ["xi_e^d (m)", f"f_e* ({u})", f"df_e^i ({u})"],
                 [[fmt_vec(rec["task_pose"]["position"], 3), fmt_vec(f0, 2), ", ".join(fmt_vec(d, 2) for d in deltas)]],
                 "Task: df_e^i = vertices of W_e^d minus f_e*" + (" (f_e* itself is vertex 0 of the simplex)."
                                                                   if rec.get("wrench_set_kind") == "simplex" else "."))
    results = Table("thesis_results", ["Time (s)", "xi_c (m)", f"vec(K_a*) ({stiffness_unit(rec)})"],
                    [[f"{rec['timings']['total']:.2f}", fmt_vec(rec["contact"]["point"], 3), fmt_vec(vec, 2, ", ")]],
                    "Results: time = total solve time; xi_c = support contact point at q*.")
    return [task, results]


def summary_blocks(doc, a) -> None:
    """Summary, solve stages, the thesis-layout tables and the nominal state."""
    rec = a.record
    v, vu = a.verdicts["optimized"], a.verdicts["unoptimized"]
    b, ub = v.binding, vu.binding
    inputs = rec.get("inputs", {})
    rows = [["task", f"{rec['task_name']} (`{inputs.get('task', {}).get('copy', 'inputs/task.yaml')}`, copied from "
                     f"`{rec.get('task_file')}`)"],
            ["robot", f"{rec['robot']} (`{inputs.get('robot', {}).get('copy', 'inputs/robot.yaml')}`), "
                      f"{len(rec['flexible_joints'])} flexible + {len(rec['actuated_joints'])} actuated joints"],
            ["contact type", a.opt.task.contact.describe()],
            ["verdict", v.status.upper()],
            ["feasibility margin (min slack)", f"{v.min_slack:.3f} {b.unit}"],
            ["binding constraint", f"{b.constraint} at vertex {b.vertex} ({b.kind})"],
            ["state problems", "; ".join(v.state_problems) or "none"],
            ["unoptimized state", f"{vu.status.upper()}, margin {vu.min_slack:.3f} {ub.unit}, binding "
                                  f"{ub.constraint} at vertex {ub.vertex}"],
            ["fraction of W_e^d inside W_e", fmt_num(rec["check"]["polytopes"]["coverage_of_W_e_d"])]]
    six = len(rec["f_e_nominal"]) == 6
    doc.add(Heading("Summary"), Table("summary", ["item", "value"], rows),
            Paragraph("Wrenches are applied by the robot on the environment, in the world frame "
                      + ("(forces in N, moments in N m)." if six else "(N).")),
            Table("solve", ["stage", "value"], stage_rows(rec), "Solve time per stage and evaluations."),
            Heading("Plan in the layout of thesis Tables 3.2 / 3.3", 3), *thesis_tables(rec))
    sc = rec["check"]["state_checks"]
    tau_unit = a.units["torque"]
    doc.add(Table("state", ["quantity", "value"], [
        [f"q_f* (base deflection, {a.units['q_f']})", fmt_vec(rec["q_f"], 4)],
        [f"f_c* ({'N, N m' if rec['contact'].get('rows') == 6 else 'N'})", fmt_vec(rec["f_c"], 2)],
        [f"tau_a* ({tau_unit})", fmt_vec(rec["tau_a"], 2)],
        [f"max |(E) residual| ({tau_unit})", f"{sc['equilibrium_residual_max']:.2e}"],
        ["task position error (m)", f"{sc['task_position_error']:.2e}"],
        ["support surface error (m)", f"{sc['contact_surface_error']:.2e}"]], "Nominal state (solution.json)."))
    again = a.opt.analysis.check.min_slack
    agree = abs(again - rec["min_slack"]) <= 1e-6 * max(1.0, abs(rec["min_slack"]))
    doc.add(Paragraph(f"Re-analysis of the stored state with the plan's own task and robot (`inputs/`) gives min slack "
                      f"{again:.6g} {b.unit} ({'agrees with' if agree else 'DIFFERS from'} solution.json: "
                      f"{rec['min_slack']:.6g} {b.unit})" + ("." if agree else "; the inputs changed since the solve.")))
