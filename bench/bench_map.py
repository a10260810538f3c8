"""Benchmark of issue 9: ``wrenchplan map`` on the dual Panda, local pool vs Dask, warm starts.

The thesis's friction task (``examples/maps/friction_wall.yaml``, scenario II) swept over
the task wall, ``task.position.y`` x ``task.position.z`` (default 8 x 5 = 40 points).
Modes, each on a fresh map folder, same grid:

* ``local1-cold``: 1 worker process, every point cold;
* ``local2-cold``: 2 worker processes, cold (speed-up = local1-cold / local2-cold, goal >= 1.8);
* ``local2-warm``: 2 workers, each point warm-started from its grid neighbour's ``q*``
  (ratio warm / cold; the verdicts of the warm map must equal the cold map's);
* ``dask2-cold``: a dask.distributed LocalCluster (2 worker processes, 1 thread each),
  through the same code path (cluster start-up not timed);
* ``interleaved``: warm against cold without a pool's scheduling noise: in this process,
  point after point in grid order, the cold solve and the warm one (from the warm series'
  own parent record) alternately first, each through ``solve_point``; summed time and the
  evaluation counts (deterministic: the work itself, a warm point's cold fallback included)
  of both series.

The per-point overhead of each engine is measured apart with trivial points (a job whose
task does not parse returns at once): wall time x workers / points, once the workers are
up. Goal: Dask's extra overhead per point < 5 % of a (median) solve.

The machine is shared; the load average at start and end is reported. Usage::

    python bench/bench_map.py [--ny 8 --nz 5] [--modes local1-cold,local2-cold,local2-warm,dask2-cold]

Writes ``bench/results/map.json`` (after every mode) and ``bench/results/map.md``.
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

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from wrenchplan.map.dataset import open_map  # noqa: E402
from wrenchplan.map.engines import DaskEngine, LocalEngine, run_points  # noqa: E402
from wrenchplan.map.run import prepare_map, run_map  # noqa: E402

from _common import RESULTS, ROOT, provenance, publish  # noqa: E402

TASK = ROOT / "examples" / "maps" / "friction_wall.yaml"
MODES = ("local1-cold", "local2-cold", "local2-warm", "dask2-cold", "interleaved")


def grid_args(a) -> list:
    def rng(lo, hi, n):
        step = (hi - lo) / (n - 1)
        return f"{lo:g}:{lo + step * (n - 1) + 1e-9:.10g}:{step:.10g}"
    return [f"task.position.y={rng(a.y0, a.y1, a.ny)}", f"task.position.z={rng(a.z0, a.z1, a.nz)}"]


def run_mode(mode: str, grid: list, folder: Path) -> dict:
    warm = mode.endswith("warm")
    job = prepare_map(TASK, grid, folder / mode, overwrite=True, warm_start=warm)
    if mode.startswith("dask"):
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            out = run_map(job, scheduler=cluster.scheduler_address)
    else:
        out = run_map(job, workers=int(mode[5]))
    ds = open_map(out.map_file)
    solve = ds["solve_time"].values[np.isfinite(ds["solve_time"].values)]
    wall = ds["wall_time"].values[np.isfinite(ds["wall_time"].values)]
    return {"mode": mode, "points": out.total, "done": out.done, "wall_s": out.elapsed, "counts": out.counts,
            "solve_time_median_s": float(np.median(solve)) if solve.size else None,
            "worker_time_sum_s": float(wall.sum()),
            "status": ds["status"].values.ravel().tolist(),
            "min_slack": [None if not np.isfinite(x) else float(x) for x in ds["min_slack"].values.ravel()],
            "warm_used": {k: int(v) for k, v in zip(*np.unique(ds["warm"].values.ravel(), return_counts=True))},
            "map_file": str(out.map_file)}


def interleaved(grid: list) -> dict:
    """Cold and warm solves of every point alternately first, in one process (see the module text)."""
    from wrenchplan.io.schema import load_mapping
    from wrenchplan.map.grid import apply_overrides, build_grid
    from wrenchplan.map.point import solve_point, warm_start_of

    mapping = load_mapping(TASK)
    g = build_grid(mapping, grid, TASK)
    series = {"cold": {}, "warm": {}}
    for i in g.points():
        parent = g.parent(i)
        order = ("cold", "warm") if i % 2 == 0 else ("warm", "cold")
        for name in order:
            ws = None if name == "cold" or parent is None else warm_start_of(series["warm"].get(parent))
            series[name][i] = solve_point({"index": i, "task_path": str(TASK), "warm_start": ws, "plans_dir": None,
                                           "mapping": apply_overrides(mapping, g.overrides(i))})
    out = {"points": g.size}
    for name, recs in series.items():
        ev = [r.get("evaluations_spent", {}) for r in recs.values()]  # a cold fallback's included
        out[name] = {"time_sum_s": sum(r["wall_time"] for r in recs.values()),
                     "config_evaluations": sum(e.get("config", 0) for e in ev),
                     "stiffness_evaluations": sum(e.get("stiffness", 0) for e in ev),
                     "ik_steps": sum(e.get("ik_steps", 0) for e in ev),
                     "status": [recs[i]["status"] for i in g.points()],
                     "min_slack": [recs[i].get("min_slack") for i in g.points()],
                     "warm_used": sorted({r["warm"] for r in recs.values()})}
    ratios = [series["warm"][i]["wall_time"] / series["cold"][i]["wall_time"] for i in g.points()]
    out["per_point_ratio_median"] = statistics.median(ratios)
    return out


def engine_overhead(engine, n: int) -> float:
    """Seconds per trivial point x workers (the engine's cost per point when saturated)."""
    def job(i):
        return {"index": i, "task_path": str(TASK), "mapping": {}, "warm_start": None, "plans_dir": None}

    run_points(engine, range(4), job, lambda r: None)  # workers up and imported
    t0 = time.perf_counter()
    run_points(engine, range(n), job, lambda r: None)
    return (time.perf_counter() - t0) * 2 / n


def overheads(n: int) -> dict:
    local = LocalEngine(2)
    try:
        lo = engine_overhead(local, n)
    finally:
        local.close()
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = DaskEngine(cluster.scheduler_address)
        try:
            da = engine_overhead(dask, n)
        finally:
            dask.close()
    return {"trivial_points": n, "local_s_per_point": lo, "dask_s_per_point": da}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--ny", type=int, default=8)
    p.add_argument("--nz", type=int, default=5)
    p.add_argument("--y0", type=float, default=-0.45)
    p.add_argument("--y1", type=float, default=0.25)
    p.add_argument("--z0", type=float, default=1.15)
    p.add_argument("--z1", type=float, default=1.75)
    p.add_argument("--modes", default=",".join(MODES))
    p.add_argument("--overhead-points", type=int, default=200)
    p.add_argument("--out", type=Path, default=RESULTS / "map.json")
    a = p.parse_args(argv)
    grid = grid_args(a)
    result = {"bench": "map", "task": str(TASK.relative_to(ROOT)), "grid": grid, "cpus": os.cpu_count(),
              "load_average_start": os.getloadavg(), "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
              "provenance": provenance(), "modes": {}}
    with tempfile.TemporaryDirectory(prefix="bench_map_") as tmp:
        result["overhead"] = overheads(a.overhead_points)
        a.out.write_text(json.dumps(result, indent=2) + "\n")
        for mode in a.modes.split(","):
            print(f"{mode} ...", file=sys.stderr, flush=True)
            if mode == "interleaved":
                result["interleaved"] = interleaved(grid)
            else:
                result["modes"][mode] = run_mode(mode, grid, Path(tmp))
            result["load_average_now"] = os.getloadavg()
            a.out.write_text(json.dumps(result, indent=2) + "\n")
            print(f"{mode} done", file=sys.stderr, flush=True)
    result["load_average_end"] = os.getloadavg()
    result.update(summarize(result))
    a.out.write_text(json.dumps(result, indent=2) + "\n")
    return publish(a.out, markdown(result))


def summarize(r: dict) -> dict:
    m = r["modes"]
    out = {}

    def wall(k):
        return m[k]["wall_s"] if k in m else None
    if wall("local1-cold") and wall("local2-cold"):
        out["speedup_2_workers"] = wall("local1-cold") / wall("local2-cold")
    if wall("local2-warm") and wall("local2-cold"):
        out["warm_over_cold_wall"] = wall("local2-warm") / wall("local2-cold")
        out["warm_over_cold_worker_time"] = m["local2-warm"]["worker_time_sum_s"] / m["local2-cold"]["worker_time_sum_s"]
        same = [a == b for a, b in zip(m["local2-warm"]["status"], m["local2-cold"]["status"])]
        out["warm_verdicts_equal_cold"] = f"{sum(same)}/{len(same)}"
    if "interleaved" in r:
        c, w = r["interleaved"]["cold"], r["interleaved"]["warm"]
        out["interleaved_warm_over_cold_time"] = w["time_sum_s"] / c["time_sum_s"]
        out["interleaved_warm_over_cold_config_evaluations"] = w["config_evaluations"] / c["config_evaluations"]
        out["interleaved_warm_over_cold_stiffness_evaluations"] = w["stiffness_evaluations"] / c["stiffness_evaluations"]
        same = [a == b for a, b in zip(w["status"], c["status"])]
        out["interleaved_warm_verdicts_equal_cold"] = f"{sum(same)}/{len(same)}"
    solves = [v["solve_time_median_s"] for v in m.values() if v.get("solve_time_median_s")]
    if solves and "overhead" in r:
        s = statistics.median(solves)
        o = r["overhead"]
        out["median_solve_s"] = s
        out["dask_extra_overhead_pct_of_solve"] = 100 * (o["dask_s_per_point"] - o["local_s_per_point"]) / s
    if wall("dask2-cold") and wall("local2-cold"):
        a, b = m["dask2-cold"], m["local2-cold"]
        out["dask_equals_local"] = (a["status"] == b["status"] and all(
            (x is None and y is None) or (x is not None and y is not None and abs(x - y) <= 1e-6 * max(1.0, abs(y)))
            for x, y in zip(a["min_slack"], b["min_slack"])))
        n = m["local2-cold"]["points"]
        out["dask_vs_local_map_wall_per_point_s"] = (wall("dask2-cold") - wall("local2-cold")) / n
    return out


def markdown(r: dict) -> str:
    m = r["modes"]
    la0, la1 = r["load_average_start"][0], r["load_average_end"][0]
    first = next(iter(m.values()), {"points": 0})
    lines = [
        "### map: feasibility map of the dual Panda friction task over the task wall",
        "",
        f"Grid {', '.join(f'`{g}`' for g in r['grid'])} ({first['points']} points), task `{r['task']}`, "
        f"{r['cpus']} CPUs shared with other jobs: load average {la0:.2f} at start, {la1:.2f} at end.",
        "",
        "| mode | wall [s] | per point [s] | median solve [s] | feasible / infeasible / unreachable / error | starts (warm / cold / fallback) |",
        "|---|---|---|---|---|---|",
    ]
    for k, v in m.items():
        c = v["counts"]
        w = v["warm_used"]
        lines.append(f"| {k} | {v['wall_s']:.1f} | {v['wall_s'] / v['points']:.2f} | {v['solve_time_median_s'] or 0:.2f} | "
                     f"{c['feasible']} / {c['infeasible']} / {c['unreachable']} / {c['error']} | "
                     f"{w.get('warm', 0)} / {w.get('cold', 0)} / {w.get('cold-fallback', 0)} |")
    o = r.get("overhead", {})
    lines.append("")
    if "speedup_2_workers" in r:
        lines.append(f"- Speed-up 2 workers vs 1: **{r['speedup_2_workers']:.2f}x** (goal >= 1.8x).")
    if "warm_over_cold_wall" in r:
        lines.append(f"- Warm / cold starts: wall {r['warm_over_cold_wall']:.2f}, summed worker time "
                     f"{r['warm_over_cold_worker_time']:.2f}; warm verdicts equal cold: {r['warm_verdicts_equal_cold']}.")
    if "interleaved_warm_over_cold_time" in r:
        iv = r["interleaved"]
        lines.append(f"- Warm / cold interleaved in one process (each point's two solves alternately first): summed "
                     f"time **{r['interleaved_warm_over_cold_time']:.2f}** ({iv['warm']['time_sum_s']:.1f} / "
                     f"{iv['cold']['time_sum_s']:.1f} s; per-point median {iv['per_point_ratio_median']:.2f}), (3.33) "
                     f"evaluations {r['interleaved_warm_over_cold_config_evaluations']:.2f} "
                     f"({iv['warm']['config_evaluations']} / {iv['cold']['config_evaluations']}), (3.34) evaluations "
                     f"{r['interleaved_warm_over_cold_stiffness_evaluations']:.2f}; verdicts equal: "
                     f"{r['interleaved_warm_verdicts_equal_cold']}.")
    if o:
        lines.append(f"- Engine overhead per point ({o['trivial_points']} trivial points, 2 workers): local pool "
                     f"{1e3 * o['local_s_per_point']:.2f} ms, Dask {1e3 * o['dask_s_per_point']:.2f} ms"
                     + (f"; Dask's extra = **{r['dask_extra_overhead_pct_of_solve']:.3f} %** of the median solve "
                        f"({r['median_solve_s']:.2f} s) (goal < 5 %)." if "dask_extra_overhead_pct_of_solve" in r else "."))
    if "dask_vs_local_map_wall_per_point_s" in r:
        lines.append(f"- Same map on Dask vs local pool: {r['dask_vs_local_map_wall_per_point_s']:+.2f} s per point of wall "
                     "time (includes load noise from the shared machine); same verdicts and slacks: "
                     f"{'yes' if r['dask_equals_local'] else 'NO (see the note: the library changed during the run?)'}.")
    mods = r.get("provenance", {}).get("modified_library_files", [])
    lines.append(f"- Library files modified (uncommitted) at the start: {len(mods)}; Dask workers import the library "
                 "when they start, local workers are forked from the bench process.")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
