"""Progress messages on stderr through the ``wrenchplan`` logger.

Three levels, set by the CLI (``-q``, default, ``-v``/``-vv``):

* :func:`progress` (level :data:`PROGRESS` = 25): one line per stage, shown by default;
* ``log.info``: per-seed / per-round / per-evaluation detail, shown with ``-v``;
* ``log.debug``: shown with ``-vv``.

Warnings are shown even with ``-q``, which hides progress and detail only.
"""

from __future__ import annotations

import logging

PROGRESS = 25
logging.addLevelName(PROGRESS, "PROGRESS")
log = logging.getLogger("wrenchplan")


def progress(message: str, *args) -> None:
    """A stage-level progress line (hidden by ``-q``)."""
    log.log(PROGRESS, message, *args)
