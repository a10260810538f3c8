"""One exception hierarchy for wrenchplan.

Every error a user can cause names the file and the key it comes from and, where there is a
finite set of valid values, lists them. The CLI turns any :class:`WrenchplanError` into a
one-line message and exit code 2.
"""

from __future__ import annotations

from typing import Iterable, Optional


class WrenchplanError(Exception):
    """Base class of all wrenchplan errors."""


class InputError(WrenchplanError):
    """Bad user input: a file, a key inside it and what is wrong.

    Args:
        message: what is wrong.
        file: path of the offending file (or ``None`` for values not from a file).
        key: dotted key path inside the file, e.g. ``wrench_set.deltas[2]``.
        choices: the valid values, when they form a finite set.
    """

    def __init__(
        self,
        message: str,
        file: Optional[str] = None,
        key: Optional[str] = None,
        choices: Optional[Iterable[str]] = None,
    ) -> None:
        self.file = None if file is None else str(file)
        self.key = key
        self.choices = None if choices is None else list(choices)
        self.reason = message
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.file and self.key:
            where = f"{self.file}: key '{self.key}': "
        elif self.file:
            where = f"{self.file}: "
        elif self.key:
            where = f"key '{self.key}': "
        text = where + self.reason
        if self.choices:
            text += " (valid: " + ", ".join(str(c) for c in self.choices) + ")"
        return text


class FrameNotFound(InputError):
    """A frame named in a spec does not exist in the robot model."""

    def __init__(self, name: str, frames: Iterable[str], file=None, key=None) -> None:
        frames = list(frames)
        shown = frames if len(frames) <= 40 else frames[:40] + ["..."]
        super().__init__(f"frame '{name}' is not in the robot model (link frames listed)", file, key, shown)
        self.name = name


class JointNotFound(InputError):
    """A joint named in a spec does not exist in the robot model."""

    def __init__(self, name: str, joints: Iterable[str], file=None, key=None) -> None:
        joints = list(joints)
        shown = joints if len(joints) <= 40 else joints[:40] + ["..."]
        super().__init__(f"joint '{name}' is not in the robot model", file, key, shown)
        self.name = name


class OutputExists(InputError):
    """An output would be replaced without the caller's consent (the CLI names ``--overwrite``)."""

    def __init__(self, what: str, path) -> None:
        super().__init__(f"{what} exists already; replacing it needs the overwrite option", path)


class NumericalError(WrenchplanError):
    """A numerical condition that makes the analysis meaningless (e.g. singular ``Kbar``)."""


class SolverError(WrenchplanError):
    """An optimiser or iterative solver failed (nlopt errors are re-raised as this)."""


class UnreachableError(InputError):
    """The IK cannot bring a frame to its target. Not malformed input: a negative answer
    (``solve`` writes an ``unreachable`` results folder, exit 1; a map point's status).

    Carries the target's name, the best error reached [m] or [rad] and, from the solve,
    the :class:`~wrenchplan.solve.diagnosis.Diagnosis` with the ``task`` and ``model`` it is of
    (``None`` when raised elsewhere); ``file`` and ``key`` are those of its first cause.
    """

    def __init__(self, message: str, file, key: str, target: str, error: float, diagnosis=None, task=None,
                 model=None) -> None:
        super().__init__(message, file, key)
        self.target = target
        self.error = error
        self.diagnosis = diagnosis
        self.task, self.model = task, model
