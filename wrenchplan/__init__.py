"""wrenchplan: task-wrench feasibility planning for a dual-arm robot on a flexible base.

Data flow (thesis Chapter 3, see ``shared/reference/METHOD.md``)::

    task + robot files -> specs (io) -> RobotModel (model) -> PMI IK (ik)
      -> configuration optimisation (config_opt) -> stiffness optimisation (stiffness_opt)
      -> stiffness maps (stiffness) -> polytopes (polytope, wrench_space)
      -> feasibility check (feasibility) -> solution file, meshes, report (io, cli)
"""

__version__ = "0.1.0"
