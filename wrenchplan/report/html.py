"""``report.html``: the document as ONE self-contained static page.

Images are embedded as base64 ``data:`` URIs; the only style is an inline ``<style>``; the
only script is the 3D viewer of a :class:`~.viewer.ViewerBlock` (the three.js bundle inlined
once, the GLB base64 in the page); there are no fonts or links to fetch, so the page opens offline.
"""

from __future__ import annotations

import base64
import html
import re

from . import Banner, Bullets, Document, Figure, Heading, Paragraph, Table
from .markdown import alt_text
from .viewer import VIEWER_STYLE, ViewerBlock, viewer_html, viewer_script

STYLE = """
body { font-family: sans-serif; max-width: 1400px; margin: 1.5em auto; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { border-bottom: 2px solid #444; }
h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #eee; }
td.num { font-family: monospace; }
caption { caption-side: bottom; font-style: italic; padding-top: 0.3em; text-align: left; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-style: italic; font-size: 0.9em; }
code { background: #f3f3f3; padding: 0 0.2em; }
.verdict { border: 3px solid; border-radius: 6px; padding: 0.6em 1em; margin: 1em 0 1.5em 0; }
.verdict .status { font-size: 1.6em; font-weight: bold; margin: 0 0 0.3em 0; letter-spacing: 0.03em; }
.verdict ul { margin: 0.3em 0 0 0; }
.verdict.accepted { border-color: #2e7d32; background: #e8f5e9; }
.verdict.accepted .status { color: #1b5e20; }
.verdict.rejected { border-color: #c62828; background: #ffebee; }
.verdict.rejected .status { color: #b71c1c; }
"""


def _inline(text: str) -> str:
    """Escape, then turn `code` spans into ``<code>``."""
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(str(text)))


def data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def render_html(doc: Document) -> str:
    """The page; tables carry ``id=key``, images ``id="fig-<name>"``."""
    views = any(isinstance(b, ViewerBlock) for b in doc.blocks)
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           f"<title>{html.escape(doc.title)}</title>", f"<style>{STYLE}{VIEWER_STYLE if views else ''}</style>"]
    if views:
        out.append(f"<script>{viewer_script()}</script>")
    out += ["</head>", "<body>", f"<h1>{html.escape(doc.title)}</h1>"]
    for b in doc.blocks:
        if isinstance(b, Banner):
            kind = "accepted" if b.accepted else "rejected"
            out.append(f'<div id="verdict" class="verdict {kind} {html.escape(b.status)}">'
                       f'<p class="status">VERDICT: {html.escape(b.status.upper())}</p>'
                       f"<p>{_inline(b.headline)}</p>"
                       + ("<ul>" + "".join(f"<li>{_inline(line)}</li>" for line in b.lines) + "</ul>" if b.lines else "")
                       + "</div>")
        elif isinstance(b, Heading):
            out.append(f"<h{b.level}>{_inline(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            out.append(f"<p>{_inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, Table):
            rows = ["<tr>" + "".join(f"<th>{_inline(h)}</th>" for h in b.header) + "</tr>"]
            rows += ["<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in b.rows]
            cap = f"<caption>{_inline(b.caption)}</caption>" if b.caption else ""
            out.append(f'<table id="{html.escape(b.key)}">{cap}' + "".join(rows) + "</table>")
        elif isinstance(b, Figure):
            alt = html.escape(alt_text(b.caption), quote=True)
            out.append(f'<figure><img id="fig-{html.escape(b.name)}" alt="{alt}" src="{data_uri(b.png)}">'
                       f"<figcaption>Figure: {_inline(b.caption)}</figcaption></figure>")
        elif isinstance(b, ViewerBlock):
            out.append(viewer_html(b, _inline(b.caption)))
    out += ["</body>", "</html>"]
    return "\n".join(out) + "\n"
