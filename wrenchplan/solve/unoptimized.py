"""The *unoptimised* comparison state of thesis Sec. 3.7.1.

The IK result moved to the nearest configuration that meets pose, contact, equilibrium (E)
and ``f_c in W_c`` — (3.33) with the thesis's cost weights set to zero and the cost
``|q - q_ik|^2`` (:class:`~wrenchplan.solve.config_terms.PostureTerm`) — with the default gain
``K_a`` (geometric mean of its bounds).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .cobyla import Stall
from .config_opt import solve_configuration
from .config_terms import PostureTerm
from ..model import RobotModel
from ..state import State
from .stiffness_opt import default_K_a
from ..spec.task_spec import TaskSpec

#: the nearest valid configuration need not be polished to 0.1 %: stop after 50
#: evaluations with < 1 % or < 2e-4 rad^2 progress (not in the thesis; 100 before issue 11),
#: or, while no point is feasible, after 200 with < 1 % less violation (with the projection
#: no point of impossible_wrist's posture problem is: 3000 evaluations, 4.5 s)
POSTURE_STALL = Stall(window=50, rtol=1e-2, atol=2e-4, window_infeasible=200)


def unoptimized_state(model: RobotModel, task: TaskSpec, q_ik: np.ndarray) -> State:
    """The state the robot would take without the optimisations of Algorithm 1."""
    plain = replace(task, solver=replace(task.solver, w_tau=0.0, w_fc=0.0, w_geo=0.0))
    ref = solve_configuration(model, plain, q_ik, (PostureTerm(np.array(q_ik)),), stall=POSTURE_STALL)
    return State(ref.q, ref.tau_a, ref.f_c, default_K_a(model))
