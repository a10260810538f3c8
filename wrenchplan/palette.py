"""One colour per wrench set, shared by the meshes (``io.meshes``), the report figures and
the glTF scene, so a set has the same colour in every output.

RGBA in 0-255 (the alpha is the translucency of a mesh face). Plain data: no matplotlib
or trimesh import, so io and report can both use it.
"""

from __future__ import annotations

from typing import Dict, Tuple

COLOURS: Dict[str, Tuple[int, int, int, int]] = {
    "W_e_d": (31, 119, 180, 200),   # desired set: blue
    "W_e_tau": (255, 127, 14, 110),  # torque limits: orange
    "W_e_c": (44, 160, 44, 110),     # support contact: green
    "W_e": (214, 39, 40, 140),       # feasible set: red
}
FALLBACK = (128, 128, 128, 160)  # any other set (grey)


def rgba01(key: str, alpha: float | None = None) -> Tuple[float, float, float, float]:
    """The colour of set ``key`` (``"W_e:force"`` -> ``W_e``) as RGBA in 0-1; ``alpha``
    overrides the stored one."""
    r, g, b, a = COLOURS.get(key.split(":")[0], FALLBACK)
    return (r / 255, g / 255, b / 255, a / 255 if alpha is None else float(alpha))
