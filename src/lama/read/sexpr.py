"""S-expressions with source positions, and their printer (LANGUAGE.md 1).

``parse(text, file)`` turns text into a tuple of nodes; ``to_text(node)`` prints a
node so that ``parse(to_text(n)) == (n,)``.  Positions are kept on every node but
are not part of equality, so a printed and re-read tree equals the original.

Lexical rules:

- ``;`` starts a comment that runs to the end of the line.
- ``( ... )`` is a list, ``[ ... ]`` a feature path.
- ``"..."`` is a string; ``\\"``, ``\\\\`` and ``\\n`` are its escapes.
- A token that reads as a decimal integer or float is a number; a float must
  be finite and 0 or of magnitude at least
  :data:`lama.read.limits.MIN_MAGNITUDE` (no subnormal doubles).
- A token ending in ``:`` (longer than one character) is a keyword; a lone ``:``
  is the step separator of the thesis's strategies.
- Any other token is a symbol, case-insensitive (kept in upper case).
- Brackets nest at most :data:`lama.read.limits.MAX_NESTING` deep; a deeper
  one is a syntax error at that bracket (every later stage may then recurse
  over a tree without meeting Python's stack limit).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Union

from lama.errors import LamaSyntaxError, SourceSpan
from lama.read.limits import MAX_NESTING, MIN_MAGNITUDE

_INT = re.compile(r"[+-]?\d+\Z")
_FLOAT = re.compile(r"[+-]?(\d+\.\d*|\.\d+|\d+)([eE][+-]?\d+)?\Z")
_DELIMITERS = set("()[]\";")


def _span_field():
    return field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class Symbol:
    """A name, in upper case.  Never equal to a :class:`String`."""

    name: str
    span: SourceSpan | None = _span_field()


@dataclass(frozen=True, slots=True)
class Keyword:
    """``NAME:``; ``name`` is without the colon."""

    name: str
    span: SourceSpan | None = _span_field()


@dataclass(frozen=True, slots=True)
class Number:
    """An integer or float literal."""

    value: int | float
    span: SourceSpan | None = _span_field()


@dataclass(frozen=True, slots=True)
class String:
    """A double-quoted string (case kept)."""

    value: str
    span: SourceSpan | None = _span_field()


@dataclass(frozen=True, slots=True)
class Separator:
    """The lone ``:`` between a step's tag and its motion."""

    span: SourceSpan | None = _span_field()


@dataclass(frozen=True, slots=True)
class SList:
    """``( item ... )``."""

    items: tuple["Node", ...]
    span: SourceSpan | None = _span_field()

    @property
    def head(self) -> str | None:
        """The name of the first item when it is a symbol, else None."""
        if self.items and isinstance(self.items[0], Symbol):
            return self.items[0].name
        return None


@dataclass(frozen=True, slots=True)
class FeaturePath:
    """``[PART MEMBER FEATURE]``: a path of names into a part tree."""

    items: tuple["Node", ...]
    span: SourceSpan | None = _span_field()

    @property
    def names(self) -> tuple[str, ...]:
        """The path's names (every item of a well-formed path is a symbol)."""
        return tuple(item.name for item in self.items if isinstance(item, Symbol))


Node = Union[Symbol, Keyword, Number, String, Separator, SList, FeaturePath]

_CLOSERS = {"(": ")", "[": "]"}


class _Scanner:
    def __init__(self, text: str, file: str):
        self.text = text
        self.file = file
        # Lines as the scanner counts them: split on newlines only.
        self.lines = [line.rstrip("\r") for line in text.split("\n")] or [""]
        self.pos = 0
        self.line = 1
        self.col = 1

    def span(self, line: int, col: int, end_line: int | None = None, end_col: int | None = None) -> SourceSpan:
        text = self.lines[line - 1] if 0 < line <= len(self.lines) else ""
        return SourceSpan(self.file, line, col, end_line or line, end_col or col + 1, text)

    def peek(self) -> str:
        return self.text[self.pos] if self.pos < len(self.text) else ""

    def advance(self) -> str:
        ch = self.text[self.pos]
        self.pos += 1
        if ch == "\n":
            self.line += 1
            self.col = 1
        else:
            self.col += 1
        return ch

    def skip_blank(self) -> None:
        while self.pos < len(self.text):
            ch = self.peek()
            if ch == ";":
                while self.pos < len(self.text) and self.peek() != "\n":
                    self.advance()
            elif ch.isspace():
                self.advance()
            else:
                return


def _atom(token: str, span: SourceSpan) -> Node:
    if _INT.match(token):
        return Number(int(token), span)
    if _FLOAT.match(token):
        value = float(token)
        if not math.isfinite(value):
            raise LamaSyntaxError(f"expected a finite number, found {token} (too large for a double)", span)
        if value != 0.0 and abs(value) < MIN_MAGNITUDE:
            raise LamaSyntaxError(
                f"expected 0 or a number of magnitude at least {MIN_MAGNITUDE:.6g}, found {token} "
                "(too small for a double's full precision)",
                span,
            )
        return Number(value, span)
    if token == ":":
        return Separator(span)
    if token.endswith(":"):
        name = token[:-1].upper()
        if ":" in name:
            raise LamaSyntaxError(f"expected a keyword NAME:, found {token!r}", span)
        return Keyword(name, span)
    return Symbol(token.upper(), span)


def _string(sc: _Scanner) -> String:
    line, col = sc.line, sc.col
    sc.advance()  # opening quote
    out: list[str] = []
    while True:
        if sc.pos >= len(sc.text):
            raise LamaSyntaxError("expected a closing '\"' for this string, found the end of the file", sc.span(line, col))
        ch = sc.advance()
        if ch == '"':
            return String("".join(out), sc.span(line, col, sc.line, sc.col))
        if ch == "\\":
            if sc.pos >= len(sc.text):
                continue
            esc = sc.advance()
            out.append({"n": "\n", "t": "\t"}.get(esc, esc))
        else:
            out.append(ch)


def parse(text: str, file: str = "<string>") -> tuple[Node, ...]:
    """Every top-level form of ``text``; a syntax error raises with its position."""
    sc = _Scanner(text, file)
    # Each open bracket on the stack: (opening char, span, items so far).
    stack: list[tuple[str, SourceSpan, list[Node]]] = []
    top: list[Node] = []
    while True:
        sc.skip_blank()
        if sc.pos >= len(sc.text):
            break
        ch = sc.peek()
        line, col = sc.line, sc.col
        items = stack[-1][2] if stack else top
        if ch in "([":
            sc.advance()
            if len(stack) >= MAX_NESTING:
                raise LamaSyntaxError(
                    f"expected brackets nested at most {MAX_NESTING} deep, found this {ch!r} "
                    f"{len(stack) + 1} deep",
                    sc.span(line, col),
                )
            stack.append((ch, sc.span(line, col), []))
        elif ch in ")]":
            sc.advance()
            here = sc.span(line, col)
            if not stack:
                raise LamaSyntaxError(f"expected a form, found an unmatched {ch!r}", here)
            opener, open_span, its = stack.pop()
            if _CLOSERS[opener] != ch:
                raise LamaSyntaxError(
                    f"expected {_CLOSERS[opener]!r} to close the {opener!r} at line {open_span.line}, "
                    f"column {open_span.column}, found {ch!r}",
                    here,
                )
            span = SourceSpan(file, open_span.line, open_span.column, line, col + 1, open_span.text)
            node: Node = SList(tuple(its), span) if opener == "(" else _feature_path(its, span)
            (stack[-1][2] if stack else top).append(node)
        elif ch == '"':
            items.append(_string(sc))
        else:
            start = sc.pos
            while sc.pos < len(sc.text) and not sc.peek().isspace() and sc.peek() not in _DELIMITERS:
                sc.advance()
            token = sc.text[start : sc.pos]
            items.append(_atom(token, sc.span(line, col, line, sc.col)))
    if stack:
        opener, open_span, _ = stack[-1]
        raise LamaSyntaxError(
            f"expected {_CLOSERS[opener]!r} to close this {opener!r}, found the end of the file",
            open_span,
        )
    return tuple(top)


def _feature_path(items: list[Node], span: SourceSpan) -> FeaturePath:
    if not items:
        raise LamaSyntaxError("expected a feature path [PART MEMBER FEATURE], found []", span)
    for item in items:
        if not isinstance(item, Symbol):
            raise LamaSyntaxError(
                f"expected a name in the feature path, found {to_text(item)}", item.span or span
            )
    return FeaturePath(tuple(items), span)


def _float_text(value: float) -> str:
    text = repr(value)
    if text in ("inf", "-inf", "nan") or (value != 0.0 and abs(value) < MIN_MAGNITUDE):
        raise ValueError(f"cannot print the number {text}")  # the reader would refuse it
    return text


def to_text(node: Node) -> str:
    """The node as source text, re-readable to an equal node."""
    if isinstance(node, Symbol):
        return node.name
    if isinstance(node, Keyword):
        return node.name + ":"
    if isinstance(node, Number):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise TypeError(f"not a number: {node.value!r}")
        return str(node.value) if isinstance(node.value, int) else _float_text(node.value)
    if isinstance(node, String):
        escaped = node.value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
        return f'"{escaped}"'
    if isinstance(node, Separator):
        return ":"
    if isinstance(node, SList):
        return "(" + " ".join(to_text(i) for i in node.items) + ")"
    if isinstance(node, FeaturePath):
        return "[" + " ".join(to_text(i) for i in node.items) + "]"
    raise TypeError(f"not a node: {node!r}")
