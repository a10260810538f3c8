"""The report's verdict: one banner at the top and the verification table.

Everything comes from the stored plan's :class:`~wrenchplan.verdict.Verdict` (``solution.json``
joined with ``verify/verify.json`` by :func:`~wrenchplan.io.plan_file.load_plan`) and from
the verification record itself (``stored.verification``); nothing is re-decided here, so
the banner, ``solution.json``, ``verify.json`` and the CLI exit code agree.
"""

from __future__ import annotations

from typing import List, Mapping, Optional, Sequence

import numpy as np

from ..statics.slack_groups import kind_of, min_over_rows, split_key
from . import Banner, Table

HEADLINES = {
    "feasible": "valid by the linear check (every vertex of W_e^d (+) B_eps inside W_e, thesis 3.22-3.26; no state "
                "problem); not verified beyond the linearization (run `wrenchplan verify`).",
    "verified": "valid by the linear check, and every verification that ran passed.",
    "infeasible": "NOT a valid plan: the linear check fails.",
    "fails-nonlinear": "NOT a valid plan: the linear check passes, but the nonlinear statics of `wrenchplan verify` fail.",
    "fails-simulation": "NOT a valid plan: the linear check passes, but the closed-loop simulation of "
                        "`wrenchplan verify --simulate` fails.",
}


# the verification rows the banner repeats (the report's verification table has them all)
BANNER_ROWS = (("nonlinear statics (E) at every vertex", ("nonlinear min slack, least-effort tau' (per kind)",
                                                         "nonlinear min slack")),
               ("closed-loop simulation", ("max support slip", "RMS tool-force error", "peak |tau - mid| / tau_lim")))


def kind_units(names: Sequence[str], units: Sequence[str]) -> dict:
    """``{"torque": "N m", "contact": "N"}``: the unit(s) of each constraint kind (callers
    add ``"q_f"``, the unit of the base deflection)."""
    out: dict = {}
    for n, u in zip(names, units):
        kind = kind_of(n)
        if u not in out.setdefault(kind, []):
            out[kind].append(u)
    return {k: " or ".join(v) for k, v in out.items()}


def slack_text(value, unit: str, digits: int = 3) -> str:
    return "n/a" if value is None else f"{float(value):.{digits}f} {unit}"


def by_kind_text(by_kind: Mapping, units: Mapping) -> str:
    """``torque 1.234 N m, contact 5.678 N``."""
    return ", ".join(f"{k} {slack_text(v, units.get(k, ''))}" for k, v in sorted(by_kind.items()) if v is not None)


def _vec_text(value, unit: str, per_row: Optional[Sequence[str]] = None) -> str:
    """``1.5 N``, ``[1.5; 0.25] N``, or with ``per_row`` units that differ ``[1.5 N; 0.02 N m]``."""
    arr = np.ravel(np.asarray(value, dtype=float)) if value is not None else np.zeros(0)
    if arr.size == 0:
        return "n/a"
    if per_row is not None and len(per_row) == arr.size and len(set(per_row)) > 1:
        return "[" + "; ".join(f"{x:.3g} {u}" for x, u in zip(arr, per_row)) + "]"
    if per_row is not None and len(per_row) == arr.size and per_row:
        unit = per_row[0]
    if arr.size == 1:
        return f"{arr[0]:.3g} {unit}"
    return "[" + "; ".join(f"{x:.3g}" for x in arr) + f"] {unit}"


def groups_text(groups) -> str:
    """``torque 1.234 N m, contact 5.678 N``."""
    return ", ".join(f"{label} {slack_text(v, u)}" for label, v, u in groups)


def parse_groups(by_group: Mapping) -> List[tuple]:
    """``{"torque [N m]": x, ...}`` (verify's ``min_slack_by_group``) as ``[(label, x, unit)]``."""
    return [(label, value, unit) for (label, unit), value in ((split_key(k), v) for k, v in by_group.items())]


def nonlinear_by_kind(nl) -> List[tuple]:
    """Smallest slack per constraint kind and unit of the nonlinear static check
    (:class:`~wrenchplan.verdict.NonlinearSummary`): its ``min_slack_by_group``, else (a
    record without groups) its ``min_slack_by_kind``."""
    if nl.min_slack_by_group:
        return parse_groups(nl.min_slack_by_group)
    return [(k, v, "") for k, v in sorted((nl.min_slack_by_kind or {}).items())]


# the differences of the nonlinear statics from the linear map: verify.json's detail, not the verdict's
DIFFERENCES = (("max_tau_difference", "max |tau_a nonlinear - linear|", "tau_difference_unit"),
               ("max_f_c_difference", "max |f_c nonlinear - linear|", "f_c_difference_unit"),
               ("max_moment_difference", "max |contact moment nonlinear - linear|", "moment_difference_unit"))


def nonlinear_rows(nl, detail: Mapping, six_rows: bool, torque_unit: str) -> List[List[str]]:
    """Rows of the nonlinear static check: the verdict's record ``nl``, and from ``detail``
    (``verify.json["nonlinear"]``) the differences nonlinear - linear."""
    rows = [["nonlinear statics (E) at every vertex", "passed" if nl.passed else "FAILED"]]
    kinds = nonlinear_by_kind(nl)
    if kinds:
        rows.append(["nonlinear min slack, least-effort tau' (per kind)", groups_text(kinds)])
    elif nl.min_slack is not None:
        rows.append(["nonlinear min slack", slack_text(nl.min_slack, nl.unit or "(N m torque, N contact)")])
    if nl.linear_prediction_min_slack_by_group:
        rows.append(["linear-map prediction at the same points (per kind)",
                     groups_text(parse_groups(nl.linear_prediction_min_slack_by_group))])
    for (key, label, unit_key), unit in zip(DIFFERENCES, (torque_unit, "N", "N m")):
        if detail.get(key) is not None and (key != "max_moment_difference" or six_rows):
            rows.append([label, slack_text(detail[key], detail.get(unit_key, unit))])
    return rows


def dynamic_rows(dyn, q_f_unit: str) -> List[List[str]]:
    """Rows of the closed-loop simulation (:class:`~wrenchplan.verdict.DynamicSummary`)."""
    err_unit = dyn.error_unit or "N"
    rows = [["closed-loop simulation", "passed" if dyn.passed else "FAILED"]]
    for label, value, unit, per_row in (
            ("max support slip", dyn.max_slip_mm, "mm", None),
            ("RMS tool-force error", dyn.rms_error, err_unit, dyn.rms_error_units),
            ("max tool-force error", dyn.max_error, err_unit, dyn.rms_error_units),
            ("peak |tau - mid| / tau_lim", dyn.peak_torque_utilization, "(1 = at the limit)", None),
            ("time in slip", dyn.time_in_slip, "s", None), ("time separated", dyn.time_separated, "s", None),
            ("max base deflection |q_f|", dyn.max_base_deflection, q_f_unit, None)):
        if value is not None and np.size(value):
            rows.append([label, _vec_text(value, unit, per_row)])
    if dyn.diverged:
        rows.append(["diverged", "yes"])
    rows += [["problem", text] for text in dyn.failures[:5]]
    return rows


def verification_rows(verdict, verification: Optional[Mapping], units: Mapping) -> List[List[str]]:
    """``[[quantity, value with unit]]`` of the verifications that ran (empty if none): the
    verdict's records, with the differences nonlinear - linear from ``verification``
    (``verify.json``)."""
    rows = []
    if verdict.nonlinear is not None:
        ver = verification or {}
        six = (ver.get("contact") or {}).get("rows") == 6
        rows += nonlinear_rows(verdict.nonlinear, ver.get("nonlinear") or {}, six, units.get("torque", "N m"))
    if verdict.dynamic is not None:
        rows += dynamic_rows(verdict.dynamic, units.get("q_f", "rad"))
    return rows


def verdict_banner(verdict, verification: Optional[Mapping], units: Mapping, changes: Sequence[str] = (),
                   unoptimized=None, record: Optional[Mapping] = None) -> Banner:
    """The banner: status, the linear check's numbers, the reasons, the verification
    numbers, the inputs changed since the solve, and the comparison state's status.
    ``record``: ``solution.json`` (its per-vertex slacks give the minimum per kind and unit)."""
    b = verdict.binding
    unit_of = constraint_units(record)
    groups = min_over_rows((v.get("slacks") for v in (record or {}).get("check", {}).get("vertices", [])), unit_of)
    per_kind = groups_text(groups) if groups else by_kind_text(verdict.min_slack_by_kind, units)
    lines = [f"linear check: min slack {slack_text(verdict.min_slack, b.unit)}, binding {b.constraint} "
             f"at vertex {b.vertex} ({b.kind})" + (f"; per kind: {per_kind}" if per_kind else "")]
    lines += [f"reason: {r}" for r in verdict.reasons]
    lines += [clearance_text(verdict.clearance)] if verdict.clearance is not None else []
    lines += [f"note: {n}" for n in verdict.notes if "clearance" not in n]
    ver_rows = verification_rows(verdict, verification, units)
    if ver_rows:
        shown = dict((k, v) for k, v in ver_rows if k != "problem")
        for head, keys in BANNER_ROWS:
            if head in shown:
                lines.append(f"{head}: {shown[head]}" + "".join(f"; {k} {shown[k]}" for k in keys if k in shown))
        lines += [f"problem: {v}" for k, v in ver_rows if k == "problem"][:3]
    else:
        lines.append("verification: none in this folder (`wrenchplan verify DIR [--simulate]` adds it)")
    if changes:
        lines += [f"INPUT CHANGED since the solve: {c}" for c in changes]
    else:
        lines.append("inputs: unchanged since the solve (task, robot spec and URDF match their recorded hashes)")
    if unoptimized is not None:
        lines.append(f"unoptimized comparison state: {unoptimized.status.upper()}, min slack "
                     f"{slack_text(unoptimized.min_slack, unoptimized.binding.unit)}")
    return Banner(verdict.status, verdict.accepted, HEADLINES.get(verdict.status, verdict.status), lines)


def clearance_text(cl) -> str:
    """One line on the collision check (issue 12, a :class:`~wrenchplan.verdict.ClearanceSummary`):
    closest pair and distance, or why it did not run."""
    if not cl.ran:
        return f"clearance: NOT CHECKED ({cl.reason if cl.reason is not None else 'no collision model'})"
    if cl.collisions:
        c = min(cl.collisions, key=lambda c: c.distance)
        return (f"clearance: COLLISION {c.pair[0]} / {c.pair[1]} ({c.kind}) {1e3 * c.distance:.1f} mm, "
                f"{len(cl.collisions)} pair(s)")
    if cl.min_distance is None:
        return "clearance: no pairs"
    pair = cl.pair or ("", "")
    return (f"clearance: min distance {1e3 * cl.min_distance:.1f} mm between {pair[0]} and {pair[1]} ({cl.kind}), "
            f"required {1e3 * (cl.required or 0.0):.0f} mm (collision meshes)")


def constraint_units(record: Optional[Mapping]) -> dict:
    """``{constraint name: unit}`` of ``solution.json``'s vertex check."""
    cons = (record or {}).get("check", {}).get("constraints", {})
    return dict(zip(cons.get("names", ()), cons.get("units", ())))


def verification_table(key: str, verdict, verification: Optional[Mapping], units: Mapping) -> Optional[Table]:
    rows = verification_rows(verdict, verification, units)
    if not rows:
        return None
    return Table(key, ["quantity", "value"], [["verdict", verdict.status.upper()]] + rows,
                 "From the plan's verdict and verify.json (slacks: >= 0 holds).")
