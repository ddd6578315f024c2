"""Reading a source file's text: a file that cannot be read is the user's error.

Both languages read their files here (``.lama`` files and their INCLUDEs,
:mod:`lama.read.model`; LLAMA programs, :mod:`lama.llama.reader`), so a
missing file, a directory, a file without permission and one that is not
UTF-8 all end the same way: a :class:`lama.errors.LamaUserError` (of the
caller's class) naming the path, at the place that named it (an INCLUDE) or
at the file itself (line 1, column 1); for bytes that are not UTF-8, at their
line and column.  A UTF-8 byte order mark at the start is skipped.
"""

from __future__ import annotations

import os
from pathlib import Path

from lama.errors import LamaUserError, SourceSpan

_BOM = "\ufeff"


def read_source(path: str | os.PathLike, error: type[LamaUserError], span: SourceSpan | None = None) -> str:
    """The text of the file at ``path``.

    Raises ``error(message, span)`` naming the path when the file cannot be
    read (``span`` is where the file was named, e.g. an INCLUDE; None for a
    file given on the command line, whose error is then at the file itself,
    line 1, column 1), or ``error`` at the first byte that is not UTF-8.
    """
    name = os.fspath(path)
    if span is None:
        span = SourceSpan(name, 1, 1)
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise error(f"expected a readable file, found no file {name}", span) from None
    except IsADirectoryError:
        raise error(f"expected a file, found the directory {name}", span) from None
    except PermissionError:
        raise error(f"expected a readable file, found {name}, which may not be read (permission denied)", span) from None
    except OSError as e:
        raise error(f"expected a readable file, found {name}: {e.strerror or e}", span) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(
            f"expected UTF-8 text, found the bytes {data[e.start:e.end]!r}, which are not UTF-8, in {name}",
            _byte_span(name, data, e.start),
        ) from None
    return text[1:] if text.startswith(_BOM) else text


def _byte_span(name: str, data: bytes, offset: int) -> SourceSpan:
    """The line and column (in characters, as the scanner counts) of byte ``offset``."""
    start = data.rfind(b"\n", 0, offset) + 1
    end = data.find(b"\n", offset)
    end = len(data) if end < 0 else end
    line = data.count(b"\n", 0, offset) + 1
    prefix = data[start:offset].decode("utf-8", "replace")
    if line == 1 and prefix.startswith(_BOM):
        prefix = prefix[1:]
    column = len(prefix) + 1
    text = data[start:end].decode("utf-8", "replace").rstrip("\r")
    if line == 1 and text.startswith(_BOM):
        text = text[1:]
    return SourceSpan(name, line, column, line, column + 1, text)
