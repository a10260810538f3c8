"""Human-readable tables for the terminal."""

from __future__ import annotations

import numpy as np


def vec(v, fmt="{:8.2f}") -> str:
    return "[" + ", ".join(fmt.format(x) for x in np.asarray(v, dtype=float)) + "]"


def check_table(summary: dict) -> str:
    """Verdict, binding constraint, a per-vertex slack table and the set volumes."""
    lines = []
    b = summary["binding"]
    lines.append(f"task {summary['task']} on {summary['robot']} "
                 f"({summary['contact']['type']} contact{'' if summary['with_contact'] else ' ignored: --no-contact'})")
    lines.append(f"verdict: {summary['verdict']['status'].upper()}   margin (min slack) {b['slack']:.3f} {b['unit']}"
                 f"   binding: {b['constraint']} at vertex {b['vertex']}")
    by_kind = ", ".join(f"{k} {v:.3f}" for k, v in summary["min_slack_by_kind"].items())
    lines.append(f"min slack by kind: {by_kind}")
    lines.append("")
    lines.append(f"{'vertex':>6}  {'f_e [N]':<34} {'min slack':>10}  binding constraint")
    names = summary["constraints"]["names"]
    units = summary["constraints"]["units"]
    for row in summary["vertices"]:
        slacks = np.array(list(row["slacks"].values()))
        j = int(np.argmin(slacks))
        flag = "  <-- violated" if slacks[j] < 0 else ""
        lines.append(f"{row['vertex']:>6}  {vec(row['f_e']):<34} {slacks[j]:>10.3f}  {names[j]} [{units[j]}]{flag}")
    lines.append("")
    p = summary["polytopes"]
    lines.append(f"{'set':<8} {'volume [' + p['volume_unit'] + ']':>22} {'vertices':>9}  clipped")
    for key, s in p["sets"].items():
        lines.append(f"{key:<8} {s['volume']:>22.4g} {s['n_vertices']:>9}  {'yes' if s['clipped'] else 'no'}")
    cov = p["coverage_of_W_e_d"]
    lines.append(f"fraction of W_e_d inside W_e: {cov:.3f}" if cov is not None else "fraction of W_e_d inside W_e: n/a")
    sc = summary["state_checks"]
    lines.append(f"state: |(E) residual| {sc['equilibrium_residual_max']:.2e} N m, pose error {sc['task_position_error']:.2e} m, "
                 f"surface error {sc['contact_surface_error']:.2e} m, min eig Kbar {sc['Kbar_min_eig']:.1f}, K_e {sc['K_e_min_eig']:.1f}")
    if summary["state_problems"]:
        lines.append("NOT A VALID PLAN: " + "; ".join(summary["state_problems"]))
    lines += [f"WARNING: {n}" for n in summary["verdict"].get("notes", [])]
    for change in summary.get("input_changes", []):
        lines.append("CHANGED INPUT: " + change)
    return "\n".join(lines)


def plan_table(record: dict, out_dir) -> str:
    """Summary of a solve: verdict, margins, stage times, optimised vs. unoptimised."""
    lines = [f"task {record['task_name']} on {record['robot']} ({record['contact']['type']} contact) -> {out_dir}"]
    why = record.get("infeasibility")
    if why:
        lines.append(f"reason ({why['kind']}): {why['message']}")
    for label, r in (("optimized", record), ("unoptimized", record["unoptimized"])):
        b = r["binding"]
        lines.append(f"{label:<12} {r['verdict']['status'].upper():<11} min slack {b['slack']:9.3f} {b['unit']:<4}"
                     f" binding {b['constraint']} (vertex {b['vertex']})")
        if r["state_problems"]:
            lines.append(" " * 13 + "problems: " + "; ".join(r["state_problems"]))
        lines += [" " * 13 + f"WARNING: {n}" for n in r["verdict"].get("notes", [])]
    t = record["timings"]
    lines.append("time [s]: " + ", ".join(f"{k} {v:.2f}" for k, v in t.items()))
    e = record["evaluations"]
    lines.append("evaluations: " + ", ".join(f"{k} {v}" for k, v in e.items()))
    lines.append(f"q_f* [rad] {vec(record['q_f'], '{:.4f}')}   f_c* [N] {vec(record['f_c'])}   contact point [m] {vec(record['contact']['point'], '{:.3f}')}")
    lines.append("K_a* diag [N m/rad] " + vec(np.diag(np.array(record['K_a'])), "{:.1f}"))
    lines.append("tau_a* [N m] " + vec(record["tau_a"], "{:.2f}"))
    return "\n".join(lines)


def unreachable_table(record: dict, out_dir, verify: bool = False) -> str:
    """The diagnosed "unreachable": the headline, each cause with the key at fault, the folder."""
    from ..solve.diagnosis import errors_text

    d = record["diagnosis"]
    lines = [f"task {record['task_name']} on {record['robot']} -> {out_dir}",
             f"UNREACHABLE  the {d['what']} cannot reach its target after {d['seeds']} IK seeds (best errors: "
             f"{errors_text(d['errors'])})"]
    for c in d["causes"]:
        lines.append(f"  {c['kind']:<11} {c['file']}: key '{c['key']}': {c['message']}")
    lines.append(f"diagnosis {d['seconds']:.2f} s; the best IK configuration is in unreachable.json"
                 + ("; nothing to verify" if verify else ""))
    return "\n".join(lines)
