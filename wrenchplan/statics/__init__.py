"""The quasi-static analysis of one state (thesis Sec. 3.3-3.4), pure functions on arrays.

* :mod:`.stiffness` — the stiffness maps under the support contact (3.14-3.28);
* :mod:`.response` — the affine response of a state to the task wrench and its torque box;
* :mod:`.polytope`, :mod:`.wrench_space` — H-/V-polytopes and ``W_e^tau``, ``W_e^c``, ``W_e`` (3.21-3.26);
* :mod:`.wrench_set` — the desired task wrench sets ``W_e^d`` (3.4);
* :mod:`.feasibility` — the vertex-by-vertex inclusion check with its margins (3.22-3.26);
* :mod:`.analysis` — one state analysed end to end, ending in its :class:`~wrenchplan.verdict.Verdict`;
* :mod:`.slack_groups` — the constraint groups of a slack vector, one kind and one unit each.

Nothing here reads or writes a file or the terminal.
"""
