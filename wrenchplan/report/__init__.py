"""``wrenchplan report``: a solution directory turned into ``report.html`` and ``report.md``.

Layout: :mod:`.build` loads the stored plan (:func:`wrenchplan.io.plan_file.load_plan`),
re-analyses its states and assembles a document of the blocks below, starting with the
verdict :class:`Banner` (:mod:`.banner`); ``*_section`` modules turn the analyses into the
blocks of one section each, ``figures_*``, :mod:`.polytope_draw` and :mod:`.robot_render`
draw the figures (pure functions, matplotlib Agg); :mod:`wrenchplan.io.robot_geometry` holds the robot's
visual meshes, :mod:`.glb_scene` builds the glTF scene; :mod:`.markdown` and :mod:`.html`
render the same document, so the two files hold the same content. Files are written only
through :mod:`wrenchplan.io.atomic`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Union

import numpy as np


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    """Plain text; ``code`` spans in backticks."""

    text: str


@dataclass(frozen=True)
class Bullets:
    items: Sequence[str]


@dataclass(frozen=True)
class Table:
    """A table; ``key`` names it (``<table id=...>`` in HTML, a comment in Markdown) so tests
    and scripts can find it. Cells are text."""

    key: str
    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """A figure: ``name`` is the file stem under ``figures/``; ``svg`` is optional."""

    name: str
    caption: str
    png: bytes
    svg: Optional[bytes] = None


@dataclass(frozen=True)
class Banner:
    """The verdict at the top of the report: ``status`` (a
    :data:`wrenchplan.verdict.STATUSES` value), whether the plan is ``accepted``, one
    ``headline`` sentence and the lines that back it (numbers with units)."""

    status: str
    accepted: bool
    headline: str
    lines: Sequence[str] = ()


Block = Union[Banner, Heading, Paragraph, Bullets, Table, Figure]


@dataclass
class Document:
    title: str
    blocks: List[Block] = field(default_factory=list)

    def add(self, *blocks: Block) -> None:
        self.blocks.extend(blocks)

    @property
    def figures(self) -> List[Figure]:
        return [b for b in self.blocks if isinstance(b, Figure)]


def to_figure(name: str, fig, caption: str, svg: bool = False, dpi: int = 100) -> Figure:
    """A :class:`Figure` block from a matplotlib figure (PNG, optionally SVG); closes it.
    The SVG is deterministic (no date; its element ids salted with ``name``, not a random
    UUID). With ``-v`` the time each figure took to render is logged."""
    import io
    import logging
    import time

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = time.perf_counter()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    svg_bytes = None
    if svg:
        sbuf = io.BytesIO()
        with matplotlib.rc_context({"svg.hashsalt": f"wrenchplan-{name}"}):
            fig.savefig(sbuf, format="svg", metadata={"Date": None})
        svg_bytes = sbuf.getvalue()
    plt.close(fig)
    logging.getLogger("wrenchplan").info("report: figure %s rendered in %.2f s (%d kB PNG%s)", name,
                                         time.perf_counter() - t0, len(buf.getvalue()) // 1024, " + SVG" if svg else "")
    return Figure(name, caption, buf.getvalue(), svg_bytes)


def fmt_vec(v, digits: int = 2, sep: str = "; ") -> str:
    """``[a; b; c]`` with fixed ``digits`` (the thesis tables' column vectors)."""
    return "[" + sep.join(f"{x:.{digits}f}" for x in np.ravel(np.asarray(v, dtype=float))) + "]"


def fmt_num(x, digits: int = 3) -> str:
    return "n/a" if x is None else f"{float(x):.{digits}f}"
