"""Algorithm 1 of the thesis, the solve pipeline: IK seed -> (3.33) -> (3.34) -> check.

* :mod:`.algorithm` — the one library call (:func:`~wrenchplan.solve.algorithm.solve_task`) and its :class:`Plan`;
* :mod:`.task_sanity` — a task checked against its robot before anything is solved;
* :mod:`.seeding`, :mod:`.ik` — deterministic starts and the PMI inverse kinematics (3.38);
* :mod:`.diagnosis` — why no seed reached its targets (an "unreachable" that names its cause);
* :mod:`.config_problem`, :mod:`.config_terms`, :mod:`.config_chart`, :mod:`.config_opt` — the
  nominal configuration problem (3.33) and its COBYLA solve on the equality manifold;
* :mod:`.stiffness_opt` — the active stiffness problem (3.34);
* :mod:`.restoration` — the stages with feasibility restoration rounds;
* :mod:`.bounds` — sound infeasibility bounds; :mod:`.unoptimized` — the comparison state (3.7.1);
* :mod:`.cobyla` — NLopt COBYLA behind one function (the only nlopt import);
* :mod:`.check` — a state analysed, its clearance joined, its polytopes built (``check-polytope``).

Files are read by :mod:`wrenchplan.api` and :mod:`wrenchplan.io`, never here.
"""
