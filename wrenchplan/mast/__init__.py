"""Chapter 2 of the thesis: the dual-arm telerobot on a telescopic mast (robots/mast_iiwa.yaml).

Modules: ``robot`` (joint partition, x_s, static equilibrium, energy), ``decomposition`` (passive
decomposition, eqs. 2.5-2.13), ``simulation`` (28-DoF forward dynamics), ``controllers``
(eqs. 2.14-2.21, 2.27), ``scenarios`` (Figs. 2.6-2.8, 2.12, 2.13), ``report`` / ``figures``
(data set and figures of a scenario run), ``support_analysis`` / ``support_simulation``
(Sec. 3.6.1: W_e^tau with and without the support, force ramp); ``modes``, ``excitation``,
``imu``, ``estimation``, ``modes_study``: Sec. 2.2.2 and 2.3.4 (POD, IMUs, MAP estimate).
"""
