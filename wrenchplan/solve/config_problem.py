"""The nominal configuration problem (thesis 3.33) as plain functions of ``z = [q; f_c/s]``.

``tau_a*`` is eliminated with the actuated rows of (E); the flexible rows of (E) become
equality constraints. Building the problem is separate from solving it
(:mod:`wrenchplan.solve.config_opt`), so the formulation can be inspected and tested.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..model import RobotModel
from ..statics.response import TorqueBox
from ..rotations import rotation_error, rotation_error_jacobian
from ..spec.task_spec import TaskSpec


@dataclass(frozen=True)
class Evaluation:
    """Everything the problem computes at one ``z``."""

    q: np.ndarray
    f_c: np.ndarray
    tau_a: np.ndarray
    flex_residual: np.ndarray
    pose_error: np.ndarray
    contact_point: np.ndarray


class ConfigProblem:
    """Cost, equalities and inequalities of (3.33) for one task.

    Scaling: ``f_c`` enters as ``f_c / force_scale``; torques are normalised by
    ``tau_lim``; pose errors are in [mm]; (E) residuals in [N m]/``residual_scale``.

    Cost ``w_tau |D^-1 tau_a|^2 + w_fc |f_c/s|^2 + w_geo ||K_geo^g + K_geo^e||_F^2``: the
    thesis's ``sum sigma_i^2`` with singular values, i.e. the squared Frobenius norm, and
    torques weighted by their limits so that 12 N m wrist joints count as much as 87 N m ones;
    plus the extra ``terms`` (:mod:`wrenchplan.solve.config_terms`: the unoptimised state's
    posture term, the restoration's capacity penalty), each ``term.value(problem, ev)``.
    """

    residual_scale = 1.0

    def __init__(self, model: RobotModel, task: TaskSpec, terms: Sequence = (), collision=None) -> None:
        self.model, self.task = model, task
        self.terms = tuple(terms)
        self.collision = collision if collision is not None and collision.ran else None
        c = task.contact
        self.n_c = c.rows
        self.force_scale = c.force_scale
        self.tau_lim = model.tau_lim
        self.box = TorqueBox.of(model)
        self.f_e = task.wrench_set.nominal
        self.n_eq = len(self.equalities(self.pack(model.neutral(), np.zeros(self.n_c))))
        self.n_ineq = len(self.inequalities(self.pack(model.neutral(), np.zeros(self.n_c))))

    # ------------------------------------------------------------ variables
    def pack(self, q: np.ndarray, f_c: np.ndarray) -> np.ndarray:
        return np.concatenate([q, np.asarray(f_c) / self.force_scale])

    def unpack(self, z: np.ndarray):
        n = self.model.nv
        return z[:n], z[n:] * self.force_scale

    def bounds(self):
        """Joint limits for ``q``; +/- 10 force scales for ``f_c``."""
        m = self.model
        big = 10.0
        return (np.concatenate([m.q_lower, -big * np.ones(self.n_c)]),
                np.concatenate([m.q_upper, big * np.ones(self.n_c)]))

    # ------------------------------------------------------------ functions
    def evaluate(self, z: np.ndarray) -> Evaluation:
        """All quantities at ``z``; the last result is cached (COBYLA asks for the cost and
        both constraint vectors at the same point)."""
        key = np.asarray(z, dtype=float).tobytes()
        cached = getattr(self, "_cache", None)
        if cached is not None and cached[0] == key:
            return cached[1]
        ev = self._evaluate(np.asarray(z, dtype=float))
        self._cache = (key, ev)
        return ev

    def _statics(self, z: np.ndarray):
        """``(q, f_c, tau, pose error, contact point)`` at ``z`` from one kinematics pass: the
        left-hand side of (E) (full, [N m]) and the frame placements it leaves in ``data.oMf``."""
        m, t = self.model, self.task
        q, f_c = self.unpack(z)
        tau = m.static_torque(q, [(m.support_frame, f_c), (m.task_frame, self.f_e)])
        oMe = m.data.oMf[m.task_frame]  # placed at q by static_torque
        err = oMe.translation - t.position
        if t.orientation is not None:
            err = np.concatenate([err, rotation_error(t.orientation, oMe.rotation)])
        return q, f_c, tau, err, m.data.oMf[m.support_frame].translation

    def _evaluate(self, z: np.ndarray) -> Evaluation:
        m = self.model
        q, f_c, tau, err, p_c = self._statics(z)
        return Evaluation(q, f_c, tau[m.act_idx], tau[m.flex_idx], err, p_c.copy())

    def cost(self, z: np.ndarray) -> float:
        ev = self.evaluate(z)
        o = self.task.solver
        value = o.w_tau * np.sum((ev.tau_a / self.tau_lim) ** 2) + o.w_fc * np.sum((ev.f_c / self.force_scale) ** 2)
        if o.w_geo > 0:
            Kg = self.model.geometric_stiffness_total(ev.q, None, self.f_e)
            value += o.w_geo * np.sum(Kg ** 2)
        for term in self.terms:
            value += term.value(self, ev)
        return float(value)

    def surface_equalities(self, p: np.ndarray) -> np.ndarray:
        """``xi_c in X_c`` (3.33b) as rows ``= 0`` [m] of the contact point ``p`` (the surface's
        :meth:`~wrenchplan.surfaces.base.Surface.equalities`)."""
        return self.task.surface.equalities(p)

    def surface_inequalities(self, p: np.ndarray) -> np.ndarray:
        """The bounds of ``X_c`` (a plane's rectangle, a bar's ends) as values ``<= 0`` [m]."""
        return self.task.surface.inequalities(p)

    def _equality_rows(self, pose_error: np.ndarray, contact_point: np.ndarray, flex_residual: np.ndarray) -> np.ndarray:
        return np.concatenate([1e3 * pose_error, 1e3 * self.surface_equalities(contact_point),
                               flex_residual / self.residual_scale])

    def equalities(self, z: np.ndarray) -> np.ndarray:
        """Pose [mm], contact on the surface [mm], flexible rows of (E) [N m]."""
        ev = self.evaluate(z)
        return self._equality_rows(ev.pose_error, ev.contact_point, ev.flex_residual)

    def equality_residual(self, z: np.ndarray) -> np.ndarray:
        """:meth:`equalities` without the bookkeeping (no :class:`Evaluation`, no cache), for
        the chart's Newton steps: the same functions, so the same numbers."""
        _, _, tau, err, p_c = self._statics(z)
        return self._equality_rows(err, p_c, tau[self.model.flex_idx])

    def contact_set_inequalities(self, f_c: np.ndarray) -> np.ndarray:
        """``f_c in W_c`` with the contact margin, ``<= 0``, scaled by the contact's force scale."""
        return self.task.contact.config_inequalities(f_c, self.task.margins.contact)

    def inequalities(self, z: np.ndarray) -> np.ndarray:
        """Torque limits (normalised), ``f_c in W_c``, surface bounds [m] and, with a collision
        model, the clearance rows (one per body-pair kind, capsule distance minus
        ``margins.clearance`` [m]; :meth:`~wrenchplan.collision.CollisionModel.clearance_rows`): all ``<= 0``."""
        ev = self.evaluate(z)
        m, mt = self.model, self.task.margins.torque
        torque = np.concatenate([(ev.tau_a - (m.tau_max - mt)) / self.tau_lim, ((m.tau_min + mt) - ev.tau_a) / self.tau_lim])
        rows = [torque, self.contact_set_inequalities(ev.f_c), self.surface_inequalities(ev.contact_point)]
        if self.collision is not None:
            rows.append(-self.collision.clearance_rows(ev.q, self.task.margins.clearance))
        return np.concatenate(rows)

    def equality_jacobian(self, z: np.ndarray) -> np.ndarray:
        """Analytic Jacobian of :meth:`equalities` (for the Gauss-Newton polish)."""
        m, t = self.model, self.task
        q, f_c = self.unpack(z)
        rows = []
        Kg = m.geometric_stiffness_total(q, f_c, self.f_e) + m.K_f_full()  # also the kinematics at q
        Je = m.current_jacobian(m.task_frame, 6)
        pose = Je[:3]
        if t.orientation is not None:
            R = m.data.oMf[m.task_frame].rotation
            pose = np.vstack([pose, rotation_error_jacobian(t.orientation, R) @ Je[3:]])
        rows.append(np.hstack([1e3 * pose, np.zeros((len(pose), self.n_c))]))
        Jc = m.current_jacobian(m.support_frame, 6)
        Jc3 = Jc[:3]
        P = t.surface.equality_jacobian(m.data.oMf[m.support_frame].translation)  # placed at q by K_geo's pass
        rows.append(np.hstack([1e3 * P @ Jc3, np.zeros((len(P), self.n_c))]))
        Jc = Jc[: self.n_c]
        rows.append(np.hstack([Kg[m.flex_idx], Jc.T[m.flex_idx] * self.force_scale]) / self.residual_scale)
        return np.vstack(rows)


def initial_contact_force(problem: ConfigProblem, q: np.ndarray) -> np.ndarray:
    """Least-squares ``f_c`` balancing the flexible rows of (E) at ``q`` (plus a preload).

    The contact kind adds the preload it needs (:meth:`~wrenchplan.contacts.base.ContactModel.preload`;
    a friction contact: at least ``contact margin + 5 N`` along ``n_c``).
    """
    m, t = problem.model, problem.task
    tau0 = m.static_torque(q, [(m.task_frame, problem.f_e)])
    Jc = m.jacobian(q, m.support_frame, problem.n_c)
    A = Jc.T[m.flex_idx]
    f_c = -np.linalg.lstsq(A, tau0[m.flex_idx], rcond=None)[0] if len(m.flex_idx) else np.zeros(problem.n_c)
    return t.contact.preload(f_c, t.margins.contact)
