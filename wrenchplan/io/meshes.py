"""Polytope meshes (PLY, STL, GLB) through trimesh."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, List

import numpy as np

from ..palette import COLOURS
from ..statics.polytope import Polytope

FORMATS = ("ply", "stl", "glb")

def polytope_mesh(poly: Polytope):
    """A watertight triangle mesh of a 3D polytope, faces outward, coloured by set name."""
    import trimesh  # imported when meshes are written (0.15 s)

    mesh = trimesh.Trimesh(vertices=poly.vertices, faces=poly.faces, process=True)
    colour = COLOURS.get(poly.name.split(":")[0], (128, 128, 128, 160))
    mesh.visual.face_colors = np.tile(colour, (len(mesh.faces), 1))
    return mesh


def write_polytope_meshes(polys: Iterable[Polytope], folder: Path, formats: Iterable[str] = FORMATS) -> List[str]:
    """Write each non-empty 3D polytope as ``<name>.<fmt>``; return the file names."""
    written = []
    for poly in polys:
        if poly is None or poly.is_empty or poly.dim != 3 or len(poly.faces) == 0:
            continue
        mesh = polytope_mesh(poly)
        stem = poly.name.replace(":", "_")
        for fmt in formats:
            name = f"{stem}.{fmt}"
            mesh.export(Path(folder) / name, file_type=fmt)
            written.append(name)
    return written
