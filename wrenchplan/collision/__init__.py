"""Collision checking of plans (issue 12): the robot's collision model against itself, the
support body, the task object and obstacles (:mod:`wrenchplan.environment`)."""

from .capsule_fit import CapsuleFit, fit_capsule
from .model import DEFAULT_CONTACT_DEPTH, CollisionModel
from .pairs import CONTACT_KINDS, KINDS, Pair
from .report import ClearanceReport
from .setup import CollisionSetup, LinkPairClass
from .tool_frames import ToolFrameWarning

__all__ = ["CapsuleFit", "ClearanceReport", "CollisionModel", "CollisionSetup", "CONTACT_KINDS", "DEFAULT_CONTACT_DEPTH",
           "KINDS", "LinkPairClass", "Pair", "ToolFrameWarning", "fit_capsule"]
