"""LLAMA, the target language (thesis appendix 1, V.3.2; LANGUAGE.md 8).

read -> check -> run, one module a stage:

- :mod:`lama.llama.tree`: the syntax tree, frozen values with source spans.
- :mod:`lama.llama.reader`: text to a tree, every form's shape checked up front.
- :mod:`lama.llama.printer`: a tree back to text (``read(print(p)) == p``).
- :mod:`lama.llama.check`: functions, variables and the manipulator's axes,
  and (:mod:`lama.llama.infer`) the values the text fixes, before anything
  moves.
- :mod:`lama.llama.interpreter`: the project's own evaluator over a
  :class:`lama.sim.protocol.ManipulatorBackend`, with step, time and depth bounds.

Errors (:mod:`lama.llama.errors`): :class:`LlamaSyntaxError` for a malformed
program (exit 2); :class:`LlamaRuntimeError` for a failed run (exit 1), with
:class:`ProgramError` (the program's ERROR) and :class:`LimitExceeded`.
"""

from lama.llama.check import CheckedProgram, check_program
from lama.llama.errors import LimitExceeded, LlamaRuntimeError, LlamaSyntaxError, ProgramError
from lama.llama.interpreter import Interpreter, MotionRecord, RunOptions, RunResult, run_program
from lama.llama.printer import expression_text, to_text
from lama.llama.reader import read_expression, read_file, read_program
from lama.llama.tree import Program

__all__ = [
    "CheckedProgram",
    "Interpreter",
    "LimitExceeded",
    "LlamaRuntimeError",
    "LlamaSyntaxError",
    "MotionRecord",
    "Program",
    "ProgramError",
    "RunOptions",
    "RunResult",
    "check_program",
    "expression_text",
    "read_expression",
    "read_file",
    "read_program",
    "run_program",
    "to_text",
]
