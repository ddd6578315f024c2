"""The one root of every error LAMA raises, and where a user's error points.

User errors (:class:`LamaUserError`) are mistakes in the user's input: they carry
a :class:`SourceSpan` and are shown as ``file:line:column: message`` followed by
the source line and a caret, never as a traceback.  Internal errors
(:class:`LamaInternalError`) are LAMA's own bugs or broken invariants.  Planning
failures (later layers) derive from :class:`LamaPlanningError` and carry their
evidence as data.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SourceSpan:
    """A place in a source file: 1-based line and column of the first character.

    ``text`` is the whole line the span starts on, kept so that a message can
    show it with a caret even after the file is gone.
    """

    file: str
    line: int
    column: int
    end_line: int = 0
    end_column: int = 0
    text: str = ""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def context(self) -> str:
        """The source line and a caret under the span's first character."""
        if not self.text:
            return ""
        width = 1
        if self.end_line == self.line and self.end_column > self.column:
            width = self.end_column - self.column
        caret = " " * (self.column - 1) + "^" * width
        return f"    {self.text}\n    {caret}"


class LamaError(Exception):
    """Root of every error raised by LAMA."""


class LamaUserError(LamaError):
    """A mistake in the user's input, pointing at the source when it can.

    ``message`` says what was expected and what was found; ``span`` is where.
    """

    def __init__(self, message: str, span: SourceSpan | None = None, notes: tuple[str, ...] = ()):
        super().__init__(message)
        self.message = message
        self.span = span
        self.notes = tuple(notes)

    def located(self, span: SourceSpan | None) -> "LamaUserError":
        """This error with ``span`` filled in if it had none (a copy, same type)."""
        if self.span is not None or span is None:
            return self
        clone = copy.copy(self)
        clone.span = span
        return clone

    def render(self) -> str:
        """``file:line:column: message``, the source line with a caret, and notes."""
        head = f"{self.span}: {self.message}" if self.span else self.message
        parts = [head]
        if self.span is not None and self.span.context():
            parts.append(self.span.context())
        parts.extend(f"note: {n}" for n in self.notes)
        return "\n".join(parts)

    def __str__(self) -> str:
        return self.render()


class LamaSyntaxError(LamaUserError):
    """The text is not a well-formed S-expression."""


class LamaModelError(LamaUserError):
    """The forms are well formed but do not describe a valid model."""


class UnderdeterminedError(LamaModelError):
    """Symbolic links leave an object with free degrees of freedom.

    ``free`` names each free degree of freedom, e.g. ``"translation along BAR x"``.
    """

    def __init__(self, message: str, span: SourceSpan | None = None, free: tuple[str, ...] = ()):
        super().__init__(message, span)
        self.free = tuple(free)


class LamaInternalError(LamaError):
    """A broken invariant inside LAMA: a bug, not the user's mistake."""


class LamaPlanningError(LamaError):
    """A planner found no answer; subclasses carry the evidence (later layers)."""
