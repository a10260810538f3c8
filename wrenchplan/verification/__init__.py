"""``wrenchplan verify``: a plan checked beyond its linearization (issue 5).

* :mod:`.plan` — :class:`VerifyPlan`, the plan under verification (task, model, state, verdict);
* :mod:`.static_check` — the nonlinear static check at every vertex against the linear prediction;
* :mod:`.nonlinear_static` — the full nonlinear equilibrium (E) at a task wrench, contacts
  held, least-effort or controller ``tau'`` (Newton / KKT Newton on pinocchio's functions);
* :mod:`.dynamics` — forward dynamics (pinocchio ABA) and the semi-implicit Euler loop;
* :mod:`.summary` — summary figures of a run and why it fails;
* :mod:`.contact_model` — compliant support (bilateral spring 3/6 rows, Coulomb stick/slip) and wall;
* :mod:`.controller` — the controller (3.9) with the PI wrench feedback (3.30);
* :mod:`.trajectory` — surface samples of ``W_e^d``, vertex tour, drilling ramp;
* :mod:`.run` — :func:`~wrenchplan.verification.run.verify_plan`, the library entry point on a loaded plan (:func:`wrenchplan.api.verify` loads it).
"""

from .plan import VerifyPlan
from .run import SimulationOptions, VerifyResult, verify_plan

__all__ = ["SimulationOptions", "VerifyPlan", "VerifyResult", "verify_plan"]
