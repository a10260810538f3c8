"""Outputs of ``wrenchplan robot``: ``robot.png``, ``robot.urdf`` and ``robot.json``.

Written into the temporary folder of :func:`~wrenchplan.io.atomic.atomic_output_dir` (the
caller moves it into place, with the ownership marker); the picture arrives as PNG bytes
(:func:`wrenchplan.report.figures_robot.robot_sag_png`).
"""

from __future__ import annotations

from pathlib import Path

from .results import dumps


def write_robot_output(folder: Path, png: bytes, urdf_text: str, record: dict) -> None:
    """``folder/robot.png``, ``folder/robot.urdf`` (the composed model) and ``folder/robot.json``."""
    folder = Path(folder)
    (folder / "robot.png").write_bytes(png)
    (folder / "robot.urdf").write_text(urdf_text, encoding="utf-8")
    (folder / "robot.json").write_text(dumps(record), encoding="utf-8")
