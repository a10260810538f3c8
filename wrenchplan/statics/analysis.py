"""One state analysed end to end: equilibrium, stiffness maps, inclusion check, polytopes.

This is the library call behind ``wrenchplan check-polytope``; ``solve`` runs it on its
optimised and unoptimised states.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from ..errors import NumericalError
from .feasibility import FeasibilityCheck, check_response
from ..model import GeometricStiffness, RobotModel
from ..state import State
from .stiffness import StiffnessMaps, compute_stiffness_maps, effective_stiffness
from ..surfaces import surface_error
from ..spec.task_spec import TaskSpec
from ..verdict import Verdict, judge
from ..rotations import rotation_error
from .response import TorqueBox, VertexResponse
from .wrench_space import WrenchPolytopes, wrench_polytopes

RESIDUAL_TOL = 1e-3  # [N m] largest (E) residual of a valid plan


@dataclass(frozen=True)
class StateAnalysis:
    """Everything computed at one state.

    Attributes:
        equilibrium_residual: ``(n,)`` residual of (E) [N m].
        task_position_error: tool position minus ``xi_e^d`` [m].
        task_orientation_error: ``log3(R_d^T R)`` [rad] or ``None`` when orientation is free.
        contact_error: distance of the support point to ``X_c`` [m] (0 on the surface).
        contact_point: support point in the world [m].
        limit_violations: text of every violated joint or torque limit.
        K_geo: the geometric stiffness parts.
        maps: stiffness maps.
        check: the inclusion check (with the task's margins).
        with_contact: whether the support contact constraint was used.
        response: the affine vertex response (``tau_a``, ``f_c`` as functions of ``f_e``).
        verdict: the one verdict on this state (:mod:`wrenchplan.verdict`).
        ill_conditioned: why the maps are ill-conditioned (``""`` when they are not): at a
            state rejected for problems of its own, the maps are taken without the condition
            test of :func:`~wrenchplan.statics.stiffness.compute_stiffness_maps` (see :func:`analyze_state`).
    """

    equilibrium_residual: np.ndarray
    task_position_error: np.ndarray
    task_orientation_error: Optional[np.ndarray]
    contact_error: float
    contact_point: np.ndarray
    limit_violations: tuple
    K_geo: GeometricStiffness
    maps: StiffnessMaps
    check: FeasibilityCheck
    with_contact: bool
    response: Optional[VertexResponse] = None
    verdict: Optional[Verdict] = None
    ill_conditioned: str = ""

    def state_problems(self, pose_tol: float = 1e-4, residual_tol: float = RESIDUAL_TOL) -> tuple:
        """Why the state is not a valid plan besides the vertex slacks (docs/method.md, "The
        wrench polytopes and the inclusion check"): (E) residual [N m], pose and surface errors [m], limits,
        ill-conditioned maps, ``Kbar`` and ``K_e`` not positive definite. Empty when it is valid."""
        out = _problems_before_maps(self.limit_violations, self.equilibrium_residual, self.task_position_error,
                                    self.task_orientation_error, self.contact_error if self.with_contact else 0.0,
                                    pose_tol, residual_tol)
        if self.ill_conditioned:
            out.append(self.ill_conditioned)
        if self.Kbar_min_eig <= 0:
            out.append(f"Kbar not positive definite (min eigenvalue {self.Kbar_min_eig:.3g})")
        if self.K_e_min_eig <= 0:
            out.append(f"K_e not positive definite (min eigenvalue {self.K_e_min_eig:.3g})")
        return tuple(out)

    @property
    def Kbar_min_eig(self) -> float:
        """Smallest eigenvalue of the symmetric part of ``Kbar`` (stability, 3.34b)."""
        K = self.maps.Kbar
        return float(np.linalg.eigvalsh(0.5 * (K + K.T)).min())

    @property
    def K_e_min_eig(self) -> float:
        """Smallest eigenvalue of the symmetric part of ``K_e`` (3.28)."""
        K = self.maps.K_e
        return float(np.linalg.eigvalsh(0.5 * (K + K.T)).min())


def _problems_before_maps(limits: tuple, residual: np.ndarray, pos_err: np.ndarray, rot_err: Optional[np.ndarray],
                         contact_error: float, pose_tol: float, residual_tol: float) -> list:
    """The state problems that do not depend on the stiffness maps (see :meth:`StateAnalysis.state_problems`)."""
    out = list(limits)
    r = float(np.abs(residual).max())
    if r > residual_tol:
        out.append(f"equilibrium (E) residual {r:.3g} N m > {residual_tol:g}")
    e = float(np.linalg.norm(pos_err))
    if e > pose_tol:
        out.append(f"tool position error {e:.3g} m > {pose_tol:g}")
    if rot_err is not None and np.linalg.norm(rot_err) > 1e3 * pose_tol:
        out.append(f"tool orientation error {np.linalg.norm(rot_err):.3g} rad")
    if contact_error > pose_tol:
        out.append(f"support point {contact_error:.3g} m off the surface")
    return out


def torque_overload(model: RobotModel, tau_a: np.ndarray) -> tuple:
    """``(joint, tau [N m] (N for a prismatic joint), ratio)`` of the actuated joint whose nominal torque is farthest
    beyond its limits: ``ratio = |tau - mid| / half-range`` (``|tau| / tau_max`` for symmetric
    limits; > 1 outside them)."""
    mid = 0.5 * (model.tau_max + model.tau_min)
    half = np.maximum(0.5 * (model.tau_max - model.tau_min), 1e-300)
    ratio = np.abs(np.asarray(tau_a, dtype=float) - mid) / half
    k = int(np.argmax(ratio))
    return model.spec.actuated_joints[k], float(tau_a[k]), float(ratio[k])


def limit_violations(model: RobotModel, state: State, tol: float = 1e-9) -> tuple:
    """Violated position limits (3.7) and nominal torque limits (3.8), as text."""
    out = []
    for i, name in enumerate(model.joint_names):
        lo, hi, v = model.q_lower[i], model.q_upper[i], state.q[i]
        if v < lo - tol or v > hi + tol:
            out.append(f"q[{name}] = {v:.4g} outside [{lo:.4g}, {hi:.4g}]")
    for k, name in enumerate(model.spec.actuated_joints):
        lo, hi, v = model.tau_min[k], model.tau_max[k], state.tau_a[k]
        if v < lo - tol or v > hi + tol:
            out.append(f"tau_a[{name}] = {v:.4g} outside [{lo:.4g}, {hi:.4g}]")
    return tuple(out)


def linearize(model: RobotModel, q: np.ndarray, f_c: Optional[np.ndarray], f_e: np.ndarray, K_a: np.ndarray,
              task_rows: int, contact_rows: Optional[int], check: bool = True, parts: bool = True):
    """The stiffness analysis at one state: ``K_geo`` (3.16, forces fixed in the world),
    ``Kbar`` (3.15) and the maps (3.17-3.28). ``contact_rows=None``: no support contact.

    Returns ``(GeometricStiffness, StiffnessMaps)``; with ``parts=False`` (the optimisers'
    inner loops) ``(K_geo total (n, n), StiffnessMaps)``, from one pinocchio pass."""
    f_c = f_c if contact_rows is not None else None
    K_geo = model.geometric_stiffness(q, f_c, f_e) if parts else model.geometric_stiffness_total(q, f_c, f_e)
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), K_geo.total if parts else K_geo)
    J_e = model.jacobian(q, model.task_frame, task_rows)
    J_c = model.jacobian(q, model.support_frame, contact_rows) if contact_rows is not None else None
    return K_geo, compute_stiffness_maps(Kbar, J_e, model.act_idx, K_a, model.tau_lim, J_c, check=check)


def analyze_state(model: RobotModel, task: TaskSpec, state: State, with_contact: bool = True) -> StateAnalysis:
    """Equilibrium (E), ``K_geo``, ``Kbar``, maps (3.17-3.28), the vertex check (3.22/3.25)
    and the verdict."""
    q = state.q
    f_e0 = task.wrench_set.nominal
    f_c0 = state.f_c
    wrenches = [(model.support_frame, f_c0), (model.task_frame, f_e0)]
    tau_full = model.static_torque(q, wrenches)
    residual = tau_full.copy()
    residual[model.act_idx] -= state.tau_a
    oMe = model.placement(q, model.task_frame)
    pos_err = oMe.translation - task.position
    rot_err = None if task.orientation is None else rotation_error(task.orientation, oMe.rotation)
    p_c = model.placement(q, model.support_frame).translation
    contact_error = surface_error(task.surface, p_c)
    violations = limit_violations(model, state)
    rows = task.contact.rows if with_contact else None
    ill = ""
    try:
        K_geo, maps = linearize(model, q, f_c0, f_e0, state.K_a, task.task_rows, rows)
    except NumericalError as exc:
        # maps too ill-conditioned to trust, at a state already rejected for problems of its own (an
        # absurd task: e.g. a wrench far beyond every torque limit): the verdict is "infeasible" either
        # way, so take the maps without the condition test (an exact singularity still raises). At a
        # state without such problems this is a real failure of the analysis: raised.
        before = _problems_before_maps(violations, residual, pos_err, rot_err, contact_error if with_contact else 0.0,
                                       task.solver.pose_tol, RESIDUAL_TOL)
        if not before:
            raise
        try:
            K_geo, maps = linearize(model, q, f_c0, f_e0, state.K_a, task.task_rows, rows, check=False)
        except NumericalError:
            raise exc from None
        joint, tau, ratio = torque_overload(model, state.tau_a)
        why = (f"its nominal torque at {joint} is {tau:.3g}, {ratio:.3g} times its limit" if ratio > 1
               else before[0])
        ill = f"stiffness analysis ill-conditioned ({exc}); the state is rejected anyway: {why}"
    response = VertexResponse.from_maps(maps, f_e0, state.tau_a, f_c0 if with_contact else None)
    check = check_response(task.wrench_set.vertices, response, TorqueBox.of(model), task.margins,
                           task.contact if with_contact else None)
    analysis = StateAnalysis(
        residual, pos_err, rot_err, contact_error, p_c, violations, K_geo, maps, check, with_contact, response,
        ill_conditioned=ill,
    )
    return replace(analysis, verdict=judge(check, analysis.state_problems(task.solver.pose_tol)))


def polytopes_of(model: RobotModel, task: TaskSpec, state: State, analysis: StateAnalysis, clip=None) -> WrenchPolytopes:
    """The physical sets ``W_e^d``, ``W_e^tau``, ``W_e^c``, ``W_e`` of an analysed state."""
    return wrench_polytopes(task.wrench_set.vertices, analysis.response, TorqueBox.of(model),
                            task.contact if analysis.with_contact else None, clip)
