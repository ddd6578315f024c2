"""Errors of LLAMA programs: malformed (exit 2) apart from failed runs (exit 1).

LANGUAGE.md 9: exit code 2 means the input is wrong, 1 that the job ran and
failed, "an ERROR raised by a program" included.  So:

- :class:`LlamaSyntaxError` (a :class:`lama.errors.LamaUserError`): the text is
  not a well-formed LLAMA program, the program asks for something the
  manipulator it is checked against lacks (an axis such as RX on the Little
  Robot), or its text fixes a value that no run could use (a length as a
  force's threshold, a complying limit below 0: :mod:`lama.llama.infer`).
  Raised by the reader and by :func:`lama.llama.check.check_program`, before
  anything moves, at the sub-form at fault.  Exit 2.
- :class:`LlamaRuntimeError` (a :class:`lama.errors.LamaError`, *not* a user
  error): the program ran and failed at a statement: a type error in a value
  only the run knows (a function's argument), an unbound variable, a motion
  the manipulator refused.  Exit 1.  Its subclasses:
  :class:`ProgramError`, the program's own ``(ERROR "why")`` (thesis V.3.2),
  and :class:`LimitExceeded`, the step or simulated-time bound.

Every runtime error carries the span of the statement it was executing (or of
its sub-form at fault: the amount, the threshold) and the motions made so far (``trace``), so a failed run points back to the source
(STYLE.md: failure that carries its reasons).
"""

from __future__ import annotations

from lama.errors import LamaError, LamaUserError, SourceSpan


class LlamaSyntaxError(LamaUserError):
    """A malformed LLAMA program, or one its manipulator cannot run (exit 2)."""


class LlamaRuntimeError(LamaError):
    """The program failed while running, at ``span`` (exit 1).

    ``trace`` holds the :class:`lama.llama.interpreter.MotionRecord` s of the
    motions made before the failure; ``steps`` and ``time`` the counts then.
    """

    def __init__(self, message: str, span: SourceSpan | None = None, trace: tuple = (), steps: int = 0, time: float = 0.0):
        super().__init__(message)
        self.message = message
        self.span = span
        self.trace = tuple(trace)
        self.steps = steps
        self.time = time

    def render(self) -> str:
        """``file:line:column: message`` and the source line with a caret."""
        head = f"{self.span}: {self.message}" if self.span else self.message
        context = self.span.context() if self.span is not None else ""
        return head + ("\n" + context if context else "")

    def __str__(self) -> str:
        return self.render()


class ProgramError(LlamaRuntimeError):
    """The program's own ``(ERROR message)``; ``reason`` is the message alone."""

    def __init__(self, reason: str, span: SourceSpan | None = None, trace: tuple = (), steps: int = 0, time: float = 0.0):
        super().__init__(f"ERROR: {reason}", span, trace, steps, time)
        self.reason = reason


class LimitExceeded(LlamaRuntimeError):
    """The step bound (``limit`` "steps"), the simulated-time bound ("time") or
    the call-depth bound ("depth") was passed while executing the statement at
    ``span``."""

    def __init__(self, message: str, limit: str, span: SourceSpan | None = None, trace: tuple = (), steps: int = 0, time: float = 0.0):
        super().__init__(message, span, trace, steps, time)
        self.limit = limit


__all__ = ["LimitExceeded", "LlamaRuntimeError", "LlamaSyntaxError", "ProgramError"]
