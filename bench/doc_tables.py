"""The table functions of ``bench/render_docs.py``: one per ``<!-- rendered: NAME -->`` block,
each taking the JSON a benchmark wrote (``bench/results/NAME.json``) and returning markdown.
A function here formats what its bench measured and computes nothing new; its columns follow
the bench's own summary (``bench/results/NAME.md``). Where a bench's summary shows the same table,
it builds it with the ``*_table`` function here (a list of lines), so that the rows come from one
place; this module imports nothing outside the standard library (``render_docs`` runs in the tests)."""

from __future__ import annotations


def _f(x, d=2):
    return "-" if x is None else f"{x:.{d}f}"


def reference_plans(r: dict) -> str:
    """bench_reference_plans.py: solve, verify --simulate and clearance of every reference plan."""
    p = r["provenance"]
    la = p.get("load_average") or [[float("nan")], [float("nan")]]
    lines = [f"commit {p['git_head'][:10]}, load average {la[0][0]:.2f} -> {la[1][0]:.2f}", "",
             "| task | linear min slack | nonlinear min slack | RMS tool error | peak torque use | slip [mm] | "
             "clearance plan / motion [mm] | unoptimised | solve [s] | verdict |", "|" + "---|" * 10]
    for x in r["rows"]:
        rms = " / ".join(_f(v) for v in (x["rms_error"] or []))
        units = "/".join(sorted(set(x["rms_error_units"] or [])))
        lines.append(
            f"| {x['task']} | {_f(x['linear_min_slack'], 3)} {x['linear_unit']} | {_f(x['nonlinear_min_slack'], 3)} "
            f"{x['nonlinear_unit'] or ''} | {rms} {units} | {_f(x['peak_torque_utilization'])} | "
            f"{_f(x['max_slip_mm'])} | {_f(x['clearance_mm'], 0)} / {_f(x['motion_clearance_mm'], 0)} | "
            f"{x['unoptimized_status']} ({_f(x['unoptimized_min_slack'])}) | {_f(x['solve_s'], 1)} | {x['status']} |")
    return "\n".join(lines)


def solve_new_only_table(r: dict) -> list[str]:
    """The per-task table of ``bench_solve.py --new-only`` (also its own summary): the served-CLI
    column only when some task has it; a task whose solve failed is one ``error:`` row."""
    served = any("served" in t["new"].get("cli", {}) for t in r["tasks"])
    lines = ["| task | solve_task median [s] | min-max [s] | CLI [s] | import floor [s] | "
             + ("CLI via warm server [s] | " if served else "")
             + "verdict, min slack | rounds / config / stiffness evals |",
             "|---|---|---|---|---|" + ("---|" if served else "") + "---|---|"]
    for t in r["tasks"]:
        d = t["new"]
        if "error" in d:
            lines.append(f"| {t['task']} | error: {d['error'][:60]} |" + " |" * (5 + served))
            continue
        b = d["binding"]
        lines.append(f"| {t['task']} | {d['wall']['median_s']:.2f} | {d['wall']['min_s']:.2f}-{d['wall']['max_s']:.2f} | "
                     f"{d['cli']['median_s']:.2f} | {d['cli'].get('import_floor_s', float('nan')):.2f} | "
                     + (f"{d['cli'].get('served', {}).get('median_s', float('nan')):.2f} | " if served else "")
                     + f"{'feasible' if d['feasible'] else 'INFEASIBLE'}, {d['min_slack']:.3f} {b['unit']} "
                     f"({b['constraint']}) | {d['rounds']} / {d['config_evaluations']} / {d['stiffness_evaluations']} |")
    return lines


def solve_new_only(r: dict) -> str:
    """bench_solve.py --new-only: solve_task, CLI, import floor and served CLI per task."""
    return "\n".join([f"Load average {r['loadavg_start'][0]:.2f} at start, {r['loadavg_end'][0]:.2f} at end; median of "
                      f"{r['repeats']} runs. Goal: < 1 s / < 1.5 s.", "", *solve_new_only_table(r)])


def side_by_side_table(r: dict, extra: tuple, same: str, cells) -> list[str]:
    """The table of a bench comparing ``one_process_s`` and ``forked_s`` per task (also
    ``_common.side_by_side_markdown``): ``extra`` column names, ``same`` the name of the equality
    column, ``cells(t)`` their strings for task record ``t``."""
    lines = ["| task | one process [s] | forked [s] | speed-up | " + " | ".join((*extra, same)) + " |",
             "|---|---|---|---|" + "---|" * (len(extra) + 1)]
    for t in r["tasks"]:
        lines.append(f"| {t['task']} | {t['one_process_s']:.2f} | {t['forked_s']:.2f} | {t['speedup']:.2f}x | "
                     + " | ".join(cells(t)) + " |")
    return lines


def _side_by_side(r: dict, extra: tuple, same: str, cells) -> str:
    return "\n".join([f"Load average {r['loadavg_start'][0]:.2f} at start, {r['loadavg_end'][0]:.2f} at end; "
                      f"{r['cpus']} CPUs; median of {r['repeats']}, alternating.", "",
                      *side_by_side_table(r, extra, same, cells)])


def fork(r: dict) -> str:
    """bench_fork.py: the unoptimised state forked beside the optimisation vs one process."""
    return _side_by_side(r, ("unoptimised state [s]",), "same plan to the bit",
                         lambda t: (f"{t['unoptimized_s']:.2f}", "yes" if t["same_plan"] else "NO"))


def report(r: dict) -> str:
    """bench_report.py: the report's polytope and vertex figures forked vs one process."""
    return _side_by_side(r, ("files",), "same files to the byte",
                         lambda t: (str(t["files"]), "yes" if t["same_files"] else "NO"))


def robustness_table(r: dict, flips_at: bool = False) -> list[str]:
    """The per-task table of bench_robustness.py and, when the run has one, its sweep (also the
    bench's own summary, which names the isolated flips' positions: ``flips_at``)."""
    lines = ["| task | verdicts | base min slack | min slack range | spread | max rounds |", "|---|---|---|---|---|---|"]
    for t in r["tasks"]:
        lines.append(f"| {t['task']} | {', '.join(t['verdicts'])}{'' if t['verdict_stable'] else ' (FLIPS)'} "
                     f"| {t['base_min_slack']:.3f} {t['unit']} | {t['min_slack_min']:.3f} .. {t['min_slack_max']:.3f} "
                     f"| {t['min_slack_spread']:.3f} | {t['rounds_max']} |")
    s = r.get("sweep")
    if s:
        flips = s["isolated_flips"]
        at = " at " + ", ".join(f"{v:+.2f}" for v in flips) if flips_at and flips else ""
        lines += ["", f"Sweep of {s['task']} along {s['axis']} from {s['values'][0]:+.2f} to {s['values'][-1]:+.2f} m "
                      f"({len(s['values'])} positions; F feasible, x infeasible): `{s['pattern']}`; isolated flips: "
                      f"{len(flips)}{at}.", "",
                  "| " + s["axis"] + " [m] | " + " | ".join(f"{v:+.2f}" for v in s["values"]) + " |",
                  "|---" * (len(s["values"]) + 1) + "|",
                  "| min slack | " + " | ".join(f"{x['min_slack']:.3f}" for x in s["rows"]) + " |"]
    return lines


def robustness(r: dict) -> str:
    """bench_robustness.py: every reference task moved +/-1 mm and seeds 1-4; a sweep along y."""
    return "\n".join([f"Load average {r['loadavg_start'][0]:.2f} at start, {r['loadavg_end'][0]:.2f} at end.", "",
                      *robustness_table(r)])


def clearance_cost(r: dict) -> str:
    """bench_clearance_cost.py: each reference task with and without its environment."""
    lines = [f"Load average {r['load'][0][0]:.2f} -> {r['load'][1][0]:.2f}.", "",
             "| task | solve with / without [s] | ratio | (3.33) evaluations with / without | "
             "us per (3.33) evaluation with / without | verdict with / without | plan clearance [mm] |",
             "|---|---|---|---|---|---|---|"]
    for x in r["rows"]:
        w, o = x["median"]["with"], x["median"]["without"]
        rw, ro = x["runs"]["with"][0], x["runs"]["without"][0]
        clear = "-" if rw.get("clearance_mm") is None else f"{rw['clearance_mm']:.0f}"
        lines.append(f"| {x['task']} | {w['wall_s']:.2f} / {o['wall_s']:.2f} | {w['wall_s'] / o['wall_s']:.2f} | "
                     f"{w['config_evaluations']:.0f} / {o['config_evaluations']:.0f} | {w['us_per_config_eval']:.0f} / "
                     f"{o['us_per_config_eval']:.0f} | {rw['status']} / {ro['status']} | {clear} |")
    return "\n".join(lines)


def collision(r: dict) -> str:
    """bench_collision.py: the cost of one clearance evaluation, capsules to meshes."""
    med = r["median_s_per_evaluation"]
    lines = [f"dual Panda, {r['geometries']} collision meshes, {r['pairs']} checked pairs ("
             + ", ".join(f"{k} {v}" for k, v in r["pairs_by_kind"].items())
             + f"); {r['configurations']} configurations x {r['repeats']} repeats, median; {r['cpus']} CPUs, load "
             f"{r['load_average'][0]:.2f}. Model build {r['build_s']:.2f} s (capsule fits), "
             f"{r['rebuild_s_cached_fits']:.2f} s with the fits cached.", "",
             "| evaluation | ms per configuration | ratio to capsules |", "|---|---|---|"]
    lines += [f"| {k} | {1e3 * v:.3f} | {v / med['capsules']:.1f} |" for k, v in med.items()]
    lines += ["", f"Capsule distance minus mesh distance, max over all pairs and configurations: "
                  f"{1e3 * r['max_capsule_minus_mesh_m']:.3f} mm (<= 0: the capsules contain the meshes)."]
    return "\n".join(lines)


def diagnosis_table(r: dict) -> list[str]:
    """The per-case table of bench_diagnosis.py and its largest diagnosis time (also its own summary)."""
    lines = ["| case | solve to 'unreachable' [s] | of which diagnosis [s] (max) | causes (kind: key) |", "|---|---|---|---|"]
    for name, c in r["cases"].items():
        causes = "; ".join(f"{k}: `{key}`" for k, key in c["causes"])
        lines.append(f"| {name} | {c['solve_to_unreachable_s']:.2f} | {c['diagnosis_s']:.2f} "
                     f"({c['diagnosis_max_s']:.2f}) | {causes} |")
    worst = max(c["diagnosis_max_s"] for c in r["cases"].values())
    return lines + ["", f"Largest diagnosis time {worst:.2f} s (goal < 2 s)."]


def diagnosis(r: dict) -> str:
    """bench_diagnosis.py: the solve up to 'unreachable' and the diagnosis's own time per cause."""
    return "\n".join([f"Median of {r['repeats']}; load {r['loadavg_start'][0]:.1f}-{r['loadavg_end'][0]:.1f}.", "",
                      *diagnosis_table(r)])


def map_modes(r: dict) -> str:
    """bench_map.py: the 40-point map with 1 and 2 workers, warm and cold, Dask."""
    m = r["modes"]
    first = next(iter(m.values()))
    lines = [f"Grid {', '.join(f'`{g}`' for g in r['grid'])} ({first['points']} points), task `{r['task']}`, "
             f"{r['cpus']} CPUs shared with other jobs: load average {r['load_average_start'][0]:.2f} at start, "
             f"{r['load_average_end'][0]:.2f} at end.", "",
             "| mode | wall [s] | per point [s] | median solve [s] | feasible / infeasible / unreachable / error | "
             "starts (warm / cold / fallback) |", "|---|---|---|---|---|---|"]
    for k, v in m.items():
        c, w = v["counts"], v["warm_used"]
        lines.append(f"| {k} | {v['wall_s']:.1f} | {v['wall_s'] / v['points']:.2f} | {v['solve_time_median_s'] or 0:.2f} | "
                     f"{c['feasible']} / {c['infeasible']} / {c['unreachable']} / {c['error']} | "
                     f"{w.get('warm', 0)} / {w.get('cold', 0)} / {w.get('cold-fallback', 0)} |")
    iv, o = r["interleaved"], r["overhead"]
    lines += ["",
              f"- Speed-up 2 workers vs 1: **{r['speedup_2_workers']:.2f}x** (goal >= 1.8x).",
              f"- Warm / cold starts: wall {r['warm_over_cold_wall']:.2f}, summed worker time "
              f"{r['warm_over_cold_worker_time']:.2f}; warm verdicts equal cold: {r['warm_verdicts_equal_cold']}.",
              f"- Warm / cold interleaved in one process (each point's two solves alternately first): summed time "
              f"**{r['interleaved_warm_over_cold_time']:.2f}** ({iv['warm']['time_sum_s']:.1f} / {iv['cold']['time_sum_s']:.1f} s; "
              f"per-point median {iv['per_point_ratio_median']:.2f}), (3.33) evaluations "
              f"{r['interleaved_warm_over_cold_config_evaluations']:.2f} ({iv['warm']['config_evaluations']} / "
              f"{iv['cold']['config_evaluations']}), (3.34) evaluations "
              f"{r['interleaved_warm_over_cold_stiffness_evaluations']:.2f}; verdicts equal: "
              f"{r['interleaved_warm_verdicts_equal_cold']}.",
              f"- Engine overhead per point ({o['trivial_points']} trivial points, 2 workers): local pool "
              f"{1e3 * o['local_s_per_point']:.2f} ms, Dask {1e3 * o['dask_s_per_point']:.2f} ms; Dask's extra = "
              f"**{r['dask_extra_overhead_pct_of_solve']:.3f} %** of the median solve ({r['median_solve_s']:.2f} s) (goal < 5 %).",
              f"- Same map on Dask vs local pool: {r['dask_vs_local_map_wall_per_point_s']:+.2f} s per point of wall time "
              f"(includes load noise from the shared machine); same verdicts and slacks: "
              f"{'yes' if r['dask_equals_local'] else 'NO'}."]
    return "\n".join(lines)


def polytopes(r: dict) -> str:
    """bench_polytopes.py: wrenchplan's W_e against pycapacity, and where wrenchplan's time goes."""
    def ms(t, k):
        return f"{1e3 * t['timings'][k]['median_s']:.2f}"
    lines = [f"Median of {r['repeats']} interleaved runs after warm-up, time.perf_counter, {r['cpus']} CPUs, load average "
             f"{r['loadavg_start'][0]:.2f} at start. Goal: ratio <= 1.0.", "",
             "| task | wrenchplan W_e (analysis + polytopes) [ms] | pycapacity force_polytope [ms] | ratio | "
             "ratio (median of pairs) | pycapacity incl. J, g [ms] | check_state incl. the mesh clearance check [ms] |",
             "|---|---|---|---|---|---|---|"]
    for t in r["tasks"]:
        lines.append(f"| {t['task']} | {ms(t, 'wrenchplan.W_e')} | {ms(t, 'pycapacity.force_polytope')} | "
                     f"{t['ratio_wrenchplan_over_pycapacity']:.2f} | {t['ratio_median_of_pairs']:.2f} | "
                     f"{ms(t, 'pycapacity.force_polytope+J+g')} | {ms(t, 'wrenchplan.check_state+clearance')} |")
    lines += ["", "Where wrenchplan's time goes (median [ms]; `polytopes` = wrench_polytopes: the W_e^d hull and the "
                  "halfspace intersections W_e^tau, W_e^c, W_e with vertices, of which `qhull` = the three qhull calls "
                  "alone; `LPs` = Chebyshev-centre LPs per check_state; `analyze_state` = everything but the polytopes):", "",
              "| task | K_geo | J + Kbar | maps | inclusion check | polytopes | of which qhull | LPs | analyze_state | W_e total |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    keys = ("K_geo", "jacobians_and_Kbar", "stiffness_maps", "inclusion_check", "polytopes", "polytopes.qhull_only")
    for t in r["tasks"]:
        lines.append(f"| {t['task']} | " + " | ".join(ms(t, 'wrenchplan.' + k) for k in keys)
                     + f" | {t['chebyshev_LP_calls_per_check_state']} | {ms(t, 'wrenchplan.analyze_state')} | "
                     f"{ms(t, 'wrenchplan.W_e')} |")
    return "\n".join(lines)


def mast_scenarios(r: dict) -> str:
    """bench_mast.py: RMS x_s and tool errors per Chapter 2 scenario and controller (README table)."""
    rows = (("circle_tracking", "circle, right tool (Figs. 2.6-2.8)"), ("push_x", "push 300 N, x (Fig. 2.12)"),
            ("push_y", "push 300 N, y (Fig. 2.12)"), ("command_x", "command, both tools along x (Fig. 2.13)"),
            ("command_y", "command, both tools along y (Fig. 2.13)"))
    lines = ["| scenario | proposed x_s / EE | impedance x_s / EE | no vibration control x_s / EE | "
             "thesis x_s with / without |", "|---|---|---|---|---|"]
    for key, label in rows:
        s = r["scenarios"][key]
        cells = []
        for c in ("proposed", "impedance", "no_vibration_control"):
            m = s["metrics"][c]
            xs = m["x_s_error_rms_mm"]
            cells.append(f"{xs:.3f} / {m['ee_error_rms_mm']:.1f}" if xs < 0.01 else
                         f"{xs:.2f} / {m['ee_error_rms_mm']:.1f}" if xs < 1 else f"{xs:.1f} / {m['ee_error_rms_mm']:.1f}")
        th = s.get("thesis_x_s_rms_mm")
        cells.append(f"{th[0]:.2f} / {th[1]:.1f}" if th else "-")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def mutation(r: dict) -> str:
    """tools/mutation.py: the mutation score per core module (issue 27)."""
    t = r["total"]
    lines = [f"{t['killed']} of {t['mutants'] - t['equivalent']} mutants killed, score {100 * t['score']:.1f} % "
             f"({r['date']}, {r['tool']}; {t['equivalent']} equivalent mutants left out).", "",
             "| module | mutants | killed | survived | equivalent | other | score |", "|---|---|---|---|---|---|---|"]
    for m, x in r["modules"].items():
        score = "-" if x["score"] is None else f"{100 * x['score']:.1f} %"
        lines.append(f"| `{m}` | {x['mutants']} | {x['killed']} | {x['survived']} | {x['equivalent']} | {x['other']} "
                     f"| {score} |")
    return "\n".join(lines)


BLOCKS = {"reference_plans": reference_plans, "mutation": mutation, "solve_new_only": solve_new_only, "fork": fork, "report": report,
          "robustness": robustness, "clearance_cost": clearance_cost, "collision": collision,
          "diagnosis": diagnosis, "map": map_modes, "polytopes": polytopes, "mast_scenarios": mast_scenarios}
