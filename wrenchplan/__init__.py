"""wrenchplan: task-wrench feasibility planning for a dual-arm robot on a flexible base.

Data flow (thesis Chapter 3; the method in the project's words: ``docs/method.md``)::

    task + robot files -> specs (io, spec) -> RobotModel (model) -> PMI IK (solve.ik)
      -> configuration optimisation (solve.config_opt) -> stiffness optimisation (solve.stiffness_opt)
      -> stiffness maps (statics.stiffness) -> polytopes (statics.polytope, statics.wrench_space)
      -> feasibility check (statics.feasibility) -> one verdict (verdict)
      -> solution file, meshes, report (io, report, cli)

The public API (:mod:`wrenchplan.api`) is importable from here: ``load_task``,
``load_robot``, ``solve``, ``check``, ``write_solution``, ``load_plan``, ``verify`` and the
result types ``Plan``, ``PolytopeCheck``, ``StoredPlan``, ``Verdict``, ``State``,
``TaskSpec``, ``RobotModel``. They are loaded on first use, so that ``import wrenchplan``
(and ``wrenchplan --help``) stays fast.
"""

from ._version import __version__

_API = ("load_task", "load_robot", "solve", "check", "write_solution", "load_plan", "verify", "write_verification",
        "build_report",
        "Plan", "PolytopeCheck", "StoredPlan", "State", "TaskSpec", "RobotModel")
__all__ = list(_API) + ["Verdict", "WrenchplanError", "InputError", "__version__"]


def __getattr__(name):
    if name in _API:
        from . import api

        return getattr(api, name)
    if name == "Verdict":
        from .verdict import Verdict

        return Verdict
    if name in ("WrenchplanError", "InputError"):
        from . import errors

        return getattr(errors, name)
    raise AttributeError(f"module 'wrenchplan' has no attribute {name!r}")
