"""``wrenchplan report``: a solution directory turned into ``report.html`` and ``report.md``.

Layout: :mod:`.build` re-analyses the plan, writes the summary tables and assembles a
document of the blocks below; ``figures_*`` and :mod:`.robot_render` draw the figures (pure
functions, matplotlib Agg) and each turns them into the blocks of its section;
:mod:`.glb_scene` builds the glTF scene; :mod:`.markdown` and :mod:`.html` render the same
document, so the two files hold the same content.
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


Block = Union[Heading, Paragraph, Bullets, Table, Figure]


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
    """A :class:`Figure` block from a matplotlib figure (PNG, optionally SVG); closes it."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    svg_bytes = None
    if svg:
        sbuf = io.BytesIO()
        fig.savefig(sbuf, format="svg")
        svg_bytes = sbuf.getvalue()
    plt.close(fig)
    return Figure(name, caption, buf.getvalue(), svg_bytes)


def fmt_vec(v, digits: int = 2, sep: str = "; ") -> str:
    """``[a; b; c]`` with fixed ``digits`` (the thesis tables' column vectors)."""
    return "[" + sep.join(f"{x:.{digits}f}" for x in np.ravel(np.asarray(v, dtype=float))) + "]"


def fmt_num(x, digits: int = 3) -> str:
    return "n/a" if x is None else f"{float(x):.{digits}f}"
