"""``wrenchplan verify``: a plan checked beyond its linearization (issue 5).

* :mod:`.nonlinear_static` — the full nonlinear equilibrium (E) at a task wrench, contacts
  held, least-effort or controller ``tau'`` (Newton / KKT Newton on pinocchio's functions);
* :mod:`.dynamics` — forward dynamics (pinocchio ABA) and the semi-implicit Euler loop;
* :mod:`.contact_model` — compliant support (bilateral spring, Coulomb stick/slip) and wall;
* :mod:`.controller` — the controller (3.9) with the PI wrench feedback (3.30);
* :mod:`.trajectory` — surface samples of ``W_e^d``, vertex tour, drilling ramp;
* :mod:`.run` — :func:`~wrenchplan.verify.run.verify_solution`, the library entry point.
"""

from .run import VERDICTS, VerifyResult, verify_solution

__all__ = ["VERDICTS", "VerifyResult", "verify_solution"]
