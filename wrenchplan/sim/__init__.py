"""The one simulation core of ``verify --simulate``, ``simulate`` and ``modes``.

* :mod:`.integrator` — the fixed-step loop :func:`~.integrator.integrate` (load hook at
  ``(t, q, v)``, sampling hook, velocity rule, ``q+ = q + dt v+``) and its velocity rules:
  semi-implicit (symplectic) Euler on pinocchio's ABA and the linearly implicit Euler of a
  stiff spring-damper;
* :mod:`.robot` — what the core needs from a robot (:class:`~.robot.Dynamics` over a
  pinocchio model/data: ``M``, ``h``, ABA, frame placements, velocities, Jacobians) and
  how external wrenches enter (``fext`` of a frame, or ``J^T f``);
* :mod:`.springs` — the compliant contacts: :class:`~.springs.PoseSpring` (bilateral
  spring-damper on a position or pose) and :class:`~.springs.CoulombSpring` (unilateral
  normal spring, Coulomb stick/slip anchor); the planning contact kinds of
  :mod:`wrenchplan.contacts` give theirs through ``ContactModel.simulated``;
* :mod:`.series` — the recorder of the time series.
"""

from .integrator import integrate, semi_implicit_velocity
from .robot import Dynamics
from .series import TimeSeries
from .springs import ContactParams, CoulombSpring, PoseSpring, SimulationUnsupported

__all__ = ["ContactParams", "CoulombSpring", "Dynamics", "PoseSpring", "SimulationUnsupported", "TimeSeries",
           "integrate", "semi_implicit_velocity"]
