"""One call per command: what ``wrenchplan <command>`` runs between parsing its options and
printing (issue 22: each CLI command parses, makes one of these calls, prints).

Each function checks its output folder before any work, runs the library calls of
:mod:`wrenchplan.api.library` (and the map, mast and report packages) and writes through
:mod:`wrenchplan.io` atomically; it returns what the command prints.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Optional, Sequence

from ..errors import InputError
from ..io.atomic import atomic_output_dir, check_writable
from ..io.robot_file import read_robot_spec
from ..model import RobotModel
from .library import (MESH_FORMATS, build_report, check_files, check_stored, load_task, verify,  # noqa: F401
                      write_solution, write_unreachable, write_verification)

log = logging.getLogger("wrenchplan")


@dataclass(frozen=True)
class SolveRun:
    """What ``wrenchplan solve`` did: the printed ``summary``, the folder's record
    (``solution.json`` or ``unreachable.json``), the folder, whether the targets were
    unreachable and whether the (joined, with ``verify``) verdict accepts the plan."""

    summary: dict
    record: dict
    out: Path
    unreachable: bool
    accepted: bool


def solve_and_write(task_path, out=None, overwrite: bool = False, formats: Iterable[str] = MESH_FORMATS,
                    with_report: bool = False, with_verify: bool = False) -> SolveRun:
    """``wrenchplan solve TASK [--verify] [--report]``: solve, write the results folder (an
    unreachable task's folder when the IK diagnosis finds the cause), then with
    ``with_verify`` verify the plan into ``DIR/verify`` (nonlinear statics and closed-loop
    simulation, default settings; the verdict becomes the joined one) and with
    ``with_report`` build the report last. The output is checked before anything is solved."""
    from ..errors import UnreachableError
    from ..io.atomic import default_output
    from ..progress import progress
    from ..solve import algorithm

    task_spec, model = load_task(Path(task_path))
    out_dir = Path(out) if out is not None else default_output("solve", task_spec.name)
    check_writable(out_dir, overwrite)
    try:
        plan = algorithm.solve_task(task_spec, model)
    except UnreachableError as exc:  # a diagnosed negative verdict: its folder
        if exc.diagnosis is None:
            raise
        record = write_unreachable(exc, out_dir, overwrite=overwrite)
        if with_report:
            build_report(out_dir, overwrite=True)
        summary = {k: record[k] for k in ("task_name", "status", "verdict", "feasible", "message")}
        summary.update(causes=record["diagnosis"]["causes"], out=str(out_dir))
        return SolveRun(summary, record, out_dir, True, False)
    record = write_solution(plan, out_dir, overwrite=overwrite, formats=formats, report=with_report and not with_verify)
    verdict = plan.verdict
    if with_verify:
        progress("verify: nonlinear statics and closed-loop simulation of the plan")
        result = verify(out_dir, simulate=True)
        write_verification(result, out_dir / "verify", overwrite=True)
        verdict = result.verdict
        record["verdict"] = verdict.to_dict()
        if with_report:
            build_report(out_dir, overwrite=True)
    summary = {k: record[k] for k in ("task_name", "verdict", "feasible", "min_slack", "binding", "timings", "evaluations")}
    summary["feasible"] = verdict.accepted
    summary["out"] = str(out_dir)
    summary["unoptimized"] = {k: record["unoptimized"][k] for k in ("verdict", "min_slack", "binding")}
    return SolveRun(summary, record, out_dir, False, verdict.accepted)


def check_and_write(task, state=None, out=None, overwrite: bool = False, with_contact: bool = True,
                    state_name: str = "optimized", formats: Iterable[str] = MESH_FORMATS):
    """``wrenchplan check-polytope``: check TASK STATE (files) or, with ``state`` None, the
    results folder ``task``; with ``out``, write ``check.json`` and the polytope meshes there
    atomically. Returns ``(summary, accepted)``."""
    from ..io.check_output import write_check_output
    from ..io.results import check_summary

    if out is not None:
        check_writable(Path(out), overwrite)
    if state is None:
        result, changes = check_stored(Path(task), state_name, with_contact=with_contact)
    else:
        result, changes = check_files(Path(task), Path(state), with_contact=with_contact), ()
    summary = check_summary(result)
    summary["input_changes"] = list(changes)
    if out is not None:
        with atomic_output_dir(Path(out), overwrite) as tmp:
            write_check_output(tmp, result, summary, formats)
    return summary, result.verdict.accepted


def simulation_options(dt: float = 1e-3, support_stiffness: float = 5e4, support_damping: float = 500.0,
                       wall_stiffness: float = 5e4, wall_damping: float = 500.0, rot_stiffness: float = 500.0,
                       rot_damping: float = 5.0, K_I: float = 10.0, reference_bandwidth: float = 0.0,
                       drilling: bool = True):
    """The closed-loop simulation settings of :func:`verify` (SI: step [s], stiffness [N/m],
    damping [N s/m], rotational [N m/rad] / [N m s/rad], ``K_I`` [1/s], bandwidth [rad/s])."""
    from ..verification.contact_model import ContactParams
    from ..verification.controller import ControllerGains
    from ..verification.run import SimulationOptions

    return SimulationOptions(dt=dt, support=ContactParams(support_stiffness, support_damping, rot_stiffness, rot_damping),
                             wall=ContactParams(wall_stiffness, wall_damping, rot_stiffness, rot_damping),
                             gains=ControllerGains(K_I=K_I, reference_bandwidth=reference_bandwidth),
                             drilling=drilling)


def verify_and_write(folder, out=None, overwrite: bool = False, samples: int = 0, simulate: bool = False,
                     state: str = "optimized", seed: int = 0, figures: bool = True, **simulation):
    """``wrenchplan verify DIR``: verify the stored plan (``simulation``: the keywords of
    :func:`simulation_options`) and write the verification to ``out`` (default
    ``DIR/verify``, ``DIR/verify_unoptimized`` for the unoptimised state), checked before
    anything runs. Returns ``(summary, result)``; ``summary["out"]`` is the folder."""
    from ..io.plan_file import VERIFY_FOLDERS

    if state not in VERIFY_FOLDERS:
        raise InputError(f"unknown state '{state}'", key="state", choices=VERIFY_FOLDERS)
    out_dir = Path(out) if out is not None else Path(folder) / VERIFY_FOLDERS[state]
    check_writable(out_dir, overwrite)
    options = simulation_options(**simulation)
    log.info("verify: %s (%s state), %d surface samples%s", folder, state, samples, ", simulating" if simulate else "")
    result = verify(Path(folder), samples=samples, simulate=simulate, state=state, seed=seed, options=options)
    summary = write_verification(result, out_dir, overwrite, figures=figures)
    summary["out"] = str(out_dir)
    return summary, result


def simulate_scenario(scenario, out=None, overwrite: bool = False):
    """``wrenchplan simulate SCENARIO``: run the Chapter 2 scenario under each of its
    controllers and write ``timeseries.nc``, the figures and ``summary.json`` to ``out``
    (default ``reports/sim_<scenario name>``) atomically. Returns ``(summary, folder)``."""
    from ..io.atomic import default_output
    from ..io.scenario_file import read_scenario
    from ..io.scenario_output import write_scenario_output
    from ..mast.figures import scenario_figures
    from ..mast.report import scenario_dataset, scenario_summary
    from ..mast.robot import MastRobot
    from ..mast.scenarios import run_scenario

    spec = read_scenario(Path(scenario))
    final = Path(out) if out is not None else default_output("simulate", spec.name)
    check_writable(final, overwrite)
    robot = MastRobot(read_robot_spec(Path(spec.robot)))
    log.info("simulating %s: %s for %.1f s", spec.name, ", ".join(spec.controllers), spec.duration)
    runs = run_scenario(robot, spec)
    summary = scenario_summary(spec, runs)
    with atomic_output_dir(final, overwrite) as tmp:
        write_scenario_output(tmp, scenario_dataset(robot, spec, runs), scenario_figures(robot, spec, runs), summary)
    return summary, final


def modes(robot_spec, **settings):
    """The mast modes study of a mast robot spec file (``settings``: the keywords of
    :func:`wrenchplan.mast.modes_run.study_spec`); a :class:`~wrenchplan.mast.modes_run.ModesRun`."""
    from ..mast.modes_run import run_modes

    return run_modes(read_robot_spec(Path(robot_spec)), **settings)


def write_modes(run, out, overwrite: bool = False) -> Path:
    """Write a modes study (``modes.nc``, ``modes.png``, ``singular_values.png``,
    ``estimate.png``, ``summary.json``) to ``out`` atomically; returns the folder."""
    from ..io.modes_output import write_modes_output
    from ..mast.modes_run import modes_dataset
    from ..report.figures_modes import modes_figures_png

    out = Path(out)
    with atomic_output_dir(out, overwrite) as tmp:
        write_modes_output(tmp, modes_dataset(run), modes_figures_png(run), run.summary)
    return out


def modes_to(robot_spec, out=None, overwrite: bool = False, **settings):
    """``wrenchplan modes ROBOT_SPEC``: the output (default ``reports/modes_<robot>``) checked,
    the study run (:func:`modes`) and written (:func:`write_modes`). Returns ``(run, folder)``."""
    from ..io.atomic import default_output
    from ..mast.modes_run import run_modes

    spec = read_robot_spec(Path(robot_spec))
    final = Path(out) if out is not None else default_output("modes", spec.name)
    check_writable(final, overwrite)
    run = run_modes(spec, **settings)
    return run, write_modes(run, final, overwrite)


def describe_robot(spec, out=None, overwrite: bool = False, write_srdf=None, write_pairs=None, samples: int = 5000,
                   clearance: float = 0.02, exaggerate: float = 10.0):
    """``wrenchplan robot SPEC``: the model, its gravity sag and collision set-up, written to
    ``out`` (default ``reports/robot_<name>``: ``robot.png``, ``robot.urdf``, ``robot.json``)
    atomically, and with ``write_srdf`` / ``write_pairs`` the set-up as an SRDF / YAML file.
    Returns ``(description, folder)`` (:class:`~wrenchplan.robot_build.description.RobotDescription`)."""
    from ..collision.spec_model import collision_summary
    from ..io.atomic import default_output
    from ..io.robot_output import write_robot_output
    from ..io.srdf_file import SRDF_MARK, YAML_MARK, check_generated, pairs_yaml_text, srdf_text, write_generated
    from ..report.figures_robot import robot_sag_png
    from ..robot_build.description import describe_robot as describe

    model = RobotModel(read_robot_spec(Path(spec)))
    out_dir = Path(out) if out is not None else default_output("robot", model.spec.name)
    check_writable(out_dir, overwrite)
    files = [(f, mark, option, fmt) for f, mark, option, fmt in
             ((write_srdf, SRDF_MARK, "--write-srdf", srdf_text), (write_pairs, YAML_MARK, "--write-pairs", pairs_yaml_text))
             if f is not None]
    for f, mark, option, _ in files:
        check_generated(Path(f), overwrite, mark, option)
    pairs = collision_summary(model, clearance, samples)
    if files and pairs.setup is None:
        raise InputError("the URDF has no <collision> geometry: there are no collision pairs to write",
                         model.spec.source, "urdf")
    desc = describe(model, spec, pairs, out_dir, [f for f, *_ in files])
    with atomic_output_dir(out_dir, overwrite) as tmp:
        write_robot_output(tmp, robot_sag_png(model, desc.q_neutral, desc.q_loaded, exaggerate), model.urdf_text,
                           desc.record)
    for f, mark, option, fmt in files:
        write_generated(Path(f), fmt(pairs.setup, model.spec.name, model.spec.source), overwrite, mark, option)
    return desc, out_dir


def feasibility_map(task, varies: Sequence[str], out, overwrite: bool = False, workers: Optional[int] = None,
                    scheduler: Optional[str] = None, warm_start: bool = True, keep_plans: bool = False,
                    max_points: int = 2000, command: str = "", start: Optional[Callable] = None):
    """``wrenchplan map TASK --vary ...``: prepare (or resume) the map folder and solve its
    points; ``start(total, already_done)``, called once the grid is known, returns the
    per-point callback ``(record, done, total, counts)`` (or None). Returns the
    :class:`~wrenchplan.map.run.MapOutcome`."""
    from ..map.run import prepare_map, run_map

    job = prepare_map(task, varies, out, overwrite, warm_start=warm_start, keep_plans=keep_plans,
                      max_points=max_points, command=command)
    on_point = None if start is None else start(job.grid.size, len(job.store.done(job.grid)))
    return run_map(job, workers, scheduler, on_point)
