"""The statuses of a map point (the ``status`` of ``points/<stem>.json`` and, as int8 codes in
this order, of ``map.nc``): ``feasible`` / ``infeasible`` (the plan's verdict), ``unreachable``
(the IK found no pose), ``error`` (any other exception). A leaf module, so that the point
solver (:mod:`.point`), the store (:mod:`.store`) and the dataset (:mod:`.dataset`) share it
without importing each other."""

STATUSES = ("feasible", "infeasible", "unreachable", "error")
