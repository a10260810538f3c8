"""Frozen, typed specifications read from the input files (built by :mod:`wrenchplan.io`).

* :mod:`.task_spec` — the task: pose, desired wrench set, support, contact model, margins, solver;
* :mod:`.robot_spec` — the robot: URDF, elastic / actuated / locked joints, frames, limits.

The surroundings as solid bodies are :mod:`wrenchplan.environment` (below the supporting
surfaces of :mod:`wrenchplan.surfaces`, which build their support bodies from it).
"""
