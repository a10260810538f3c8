"""Independent checks of a plan (docs/method.md, "The wrench polytopes and the inclusion check"), from the robot
model alone: pinocchio and numpy only, nothing from wrenchplan's analysis code.

``K_geo`` is built by central finite differences of the bracket of (E); the vertex
torques and contact forces come from a dense KKT solve of the direct linear system
(unknowns dq, df_c, tau'; least D^-1-weighted tau').
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class IndependentModel:
    def __init__(self, sol: dict, folder) -> None:
        """``folder``: the results folder (``sol["urdf"]`` is relative to it)."""
        from pathlib import Path

        self.sol = sol
        self.model = pin.buildModelFromUrdf(str(Path(folder) / sol["urdf"]))
        self.data = self.model.createData()
        m = self.model
        names = list(m.names)[1:]
        assert names == sol["joint_names"]
        self.flex = np.array([m.joints[m.getJointId(n)].idx_v for n in sol["flexible_joints"]], dtype=int)
        self.act = np.array([m.joints[m.getJointId(n)].idx_v for n in sol["actuated_joints"]], dtype=int)
        self.K_f = np.array(sol["K_f"], dtype=float)
        self.fe_id = m.getFrameId(sol["task_frame"])
        self.fc_id = m.getFrameId(sol["contact_frame"])
        self.n_e = sol["task_rows"]
        self.n_c = sol["contact"]["rows"]

    def jac(self, q, frame, rows):
        return pin.computeFrameJacobian(self.model, self.data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:rows]

    def bracket(self, q, f_c, f_e):
        """g(q) + S_f K_f q_f + J_c^T f_c + J_e^T f_e."""
        tau = pin.computeGeneralizedGravity(self.model, self.data, q).copy()
        tau[self.flex] += self.K_f @ q[self.flex]
        tau += self.jac(q, self.fc_id, len(f_c)).T @ f_c + self.jac(q, self.fe_id, len(f_e)).T @ f_e
        return tau

    def K_geo_fd(self, q, f_c, f_e, h=1e-6):
        n = self.model.nv
        K = np.zeros((n, n))
        for k in range(n):
            e = np.zeros(n)
            e[k] = h
            K[:, k] = (self.bracket(q + e, f_c, f_e) - self.bracket(q - e, f_c, f_e)) / (2 * h)
        Kf = np.zeros((n, n))
        Kf[np.ix_(self.flex, self.flex)] = self.K_f
        return K - Kf

    def position(self, q, frame):
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[frame].translation.copy()


def direct_vertex_response(im: IndependentModel, q, f_c, f_e0, K_a, tau_lim, df_e):
    """Solve min tau'^T D^-1 tau' s.t. Kbar dq + J_c^T df_c - S_a tau' = -J_e^T df_e,
    J_c dq = 0, J_e dq = 0 (dense KKT); return (tau_a - tau_a*, df_c, Kbar, K_e)."""
    n, n_a = im.model.nv, len(im.act)
    Kbar = im.K_geo_fd(q, f_c, f_e0)
    Kbar[np.ix_(im.flex, im.flex)] += im.K_f
    Kbar[np.ix_(im.act, im.act)] += K_a
    Jc, Je = im.jac(q, im.fc_id, im.n_c), im.jac(q, im.fe_id, im.n_e)
    Sa = np.zeros((n, n_a))
    Sa[im.act, np.arange(n_a)] = 1.0
    nc, ne = im.n_c, im.n_e
    nx = n + nc + n_a
    # equality constraints A x = b, x = [dq, df_c, tau']
    A = np.zeros((n + nc + ne, nx))
    A[:n, :n], A[:n, n:n + nc], A[:n, n + nc:] = Kbar, Jc.T, -Sa
    A[n:n + nc, :n] = Jc
    A[n + nc:, :n] = Je
    H = np.zeros((nx, nx))
    H[n + nc:, n + nc:] = np.diag(1.0 / tau_lim)
    out = []
    for df in np.atleast_2d(df_e):
        b = np.concatenate([-Je.T @ df, np.zeros(nc + ne)])
        KKT = np.block([[H, A.T], [A, np.zeros((len(A), len(A)))]])
        x = np.linalg.lstsq(KKT, np.concatenate([np.zeros(nx), b]), rcond=None)[0]
        dq, dfc, tau_p = x[:n], x[n:n + nc], x[n + nc:nx]
        out.append((-K_a @ dq[im.act] + tau_p, dfc))
    # task stiffness: compliance of the tool with the support held and tau' = 0
    Kinv = np.linalg.inv(Kbar)
    G = np.linalg.solve(Jc @ Kinv @ Jc.T, Jc @ Kinv)
    N_c = np.eye(n) - Jc.T @ G
    K_e = np.linalg.inv(Je @ Kinv @ N_c @ Je.T)
    return out, Kbar, K_e
