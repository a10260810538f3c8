"""The interactive 3D view of ``report.html``: a glTF viewer over the very bytes of ``scene.glb``.

Technology: three.js (MIT, pinned in ``tools/viewer/package.json``) with its ``GLTFLoader`` and
``OrbitControls``, bundled by ``tools/build_viewer.sh`` (esbuild) into ONE file,
``assets/viewer.min.js`` (about 645 kB; licence ``assets/LICENSE.three.txt``), committed so that
installing wrenchplan needs no npm. The page inlines the bundle once and the GLB base64, so
it opens offline and fetches nothing. Chosen over meshcat's static export because the view
then shows exactly ``scene.glb`` (one scene, two consumers: what the page shows is what a
glTF viewer opens), whereas meshcat's export replays a command stream that would be a second
description of the scene, and because it adds no Python dependency (meshcat pulls zmq and
tornado for its server).

Layers: one checkbox per child of the glTF scene's root, labelled with the node's name (the
group nodes ``robot q*``, ``robot unoptimized``, ``polytopes``, ``bodies``, ``closest pair``,
``markers`` of a grouped scene, or each top-level node of a flat one); drag to rotate, wheel
to zoom, right-drag to pan, "reset view" returns to the first view. Without WebGL the block
says so and points to ``scene.glb``.
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import List

from . import Heading

#: canvas size [CSS px]
WIDTH, HEIGHT = 900, 600

VIEWER_STYLE = """
.wp-viewer { margin: 1em 0; }
.wp-viewer .wp-row { display: flex; gap: 1em; align-items: flex-start; }
.wp-viewer .wp-canvas { width: 900px; height: 600px; border: 1px solid #ddd; flex: none; }
.wp-viewer .wp-canvas canvas { display: block; }
.wp-viewer .wp-controls { font-size: 0.9em; max-height: 600px; overflow-y: auto; }
.wp-viewer .wp-layers label { display: block; white-space: nowrap; }
.wp-viewer button { margin-top: 0.6em; }
"""


@dataclass(frozen=True)
class ViewerBlock:
    """An interactive 3D view of a GLB scene: ``glb`` the bytes (those written as
    ``scene.glb``), ``caption`` one line (the force scale), ``name`` the element id stem."""

    glb: bytes
    caption: str
    name: str = "scene"


@lru_cache(maxsize=1)
def viewer_script() -> str:
    """The three.js viewer bundle (``assets/viewer.min.js``), defining ``WrenchplanViewer``."""
    text = resources.files(__package__).joinpath("assets", "viewer.min.js").read_bytes().decode("utf-8")
    if "</script" in text.lower():  # tools/build_viewer.sh refuses such a bundle too
        raise ValueError("assets/viewer.min.js contains '</script' and cannot be inlined")
    return text


def viewer_html(block: ViewerBlock, caption_html: str) -> str:
    """The block's HTML: canvas holder, layer checkboxes, reset button, caption and the call
    that mounts the viewer (the bundle itself is inlined once per page by :mod:`.html`)."""
    vid = "viewer-" + html.escape(block.name, quote=True)
    data = base64.b64encode(block.glb).decode("ascii")
    return (f'<figure class="wp-viewer" id="{vid}"><div class="wp-row">'
            f'<div class="wp-canvas" style="width:{WIDTH}px;height:{HEIGHT}px"></div>'
            '<div class="wp-controls"><div class="wp-layers"><b>Layers</b></div>'
            '<button type="button" class="wp-reset">reset view</button>'
            "<p>drag: rotate, wheel: zoom, right-drag: pan</p></div></div>"
            f"<figcaption>Interactive 3D view: {caption_html}</figcaption>"
            f'<script>WrenchplanViewer.mount(document.getElementById("{vid}"), "{data}");</script></figure>')


def view_blocks(glb: bytes, scale: float, what: str) -> List:
    """The heading and the view of a scene whose sets are drawn at ``scale`` [m/N]; ``what``
    says which plan the scene is of."""
    return [Heading("Interactive 3D view"),
            ViewerBlock(glb, f"{what}, every layer of `scene.glb` with a checkbox each; force scale "
                             f"1 N = {scale:g} m (a force f is drawn at p_e + scale f).")]
