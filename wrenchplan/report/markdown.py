"""``report.md``: the document in Markdown, figures as files under ``figures/``."""

from __future__ import annotations

from . import Banner, Bullets, Document, Figure, Heading, Paragraph, Table
from .viewer import ViewerBlock


def _text(text: str) -> str:
    """Escape Markdown's emphasis star (``q*``, ``f_e*`` are names, not emphasis)."""
    return str(text).replace("*", "\\*")


def _cell(text: str) -> str:
    return _text(text).replace("|", "\\|").replace("\n", " ")


def alt_text(caption: str) -> str:
    """The first sentence of a caption."""
    return caption.split(". ")[0].rstrip(".")


def figure_path(fig: Figure, ext: str = "png") -> str:
    return f"figures/{fig.name}.{ext}"


def render_markdown(doc: Document) -> str:
    """Markdown text; each table is preceded by ``<!-- table: key -->``."""
    out = [f"# {_text(doc.title)}", ""]
    for b in doc.blocks:
        if isinstance(b, Banner):
            out += [f"> **VERDICT: {b.status.upper()}** — {_text(b.headline)}", ">"]
            out += [f"> - {_text(line)}" for line in b.lines] + [""]
        elif isinstance(b, Heading):
            out += ["#" * b.level + " " + _text(b.text), ""]
        elif isinstance(b, Paragraph):
            out += [_text(b.text), ""]
        elif isinstance(b, Bullets):
            out += [f"- {_text(item)}" for item in b.items] + [""]
        elif isinstance(b, Table):
            out.append(f"<!-- table: {b.key} -->")
            out.append("| " + " | ".join(_cell(h) for h in b.header) + " |")
            out.append("|" + "|".join("---" for _ in b.header) + "|")
            out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in b.rows]
            if b.caption:
                out += ["", f"*{_text(b.caption)}*"]
            out.append("")
        elif isinstance(b, Figure):
            out.append(f"![{_cell(alt_text(b.caption))}]({figure_path(b)})")
            extra = f" ([SVG]({figure_path(b, 'svg')}))" if b.svg is not None else ""
            out += ["", f"*Figure: {_text(b.caption)}*{extra}", ""]
        elif isinstance(b, ViewerBlock):  # the page's interactive view; here its scene file
            out += [f"*Interactive 3D view (in `report.html`; here the same scene: [scene.glb](scene.glb), for any "
                    f"glTF viewer): {_text(b.caption)}*", ""]
    return "\n".join(out).rstrip() + "\n"
