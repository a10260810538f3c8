"""The compliant support and wall of ``verify --simulate``, from the simulation core.

The spring models are :mod:`wrenchplan.sim.springs` (:class:`PoseSpring`: a bilateral
spring-damper on a position or pose — the box-held support and the task wall;
:class:`CoulombSpring`: the frictional point support with its stick/slip anchor). Which
one holds the plan's support is the contact kind's own answer,
:meth:`wrenchplan.contacts.ContactModel.simulated`; a kind without one raises
:class:`SimulationUnsupported` with its reason, so a new kind is refused by name, never
silently simulated as another.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..sim.springs import ContactParams, CoulombSpring, PoseSpring, SimulationUnsupported

__all__ = ["ContactParams", "CoulombSpring", "PoseSpring", "SimulationUnsupported", "support_contact", "task_wall"]


def support_contact(contact, params: ContactParams, oM0: pin.SE3, f_c0: np.ndarray):
    """The simulated support of a plan's contact model (:mod:`wrenchplan.contacts`), pre-loaded at
    ``(oM0, f_c0)``: ``contact.simulated(...)``. Raises :class:`SimulationUnsupported`."""
    return contact.simulated(params, oM0.translation, oM0.rotation, f_c0)


def task_wall(params: ContactParams, oMe0: pin.SE3, f_e0: np.ndarray) -> PoseSpring:
    """The task wall holding the tool: a :class:`PoseSpring` of ``f_e*``'s rows pre-loaded at ``(oMe0, f_e0)``."""
    return PoseSpring.preloaded(params, oMe0.translation, f_e0, oMe0.rotation)
