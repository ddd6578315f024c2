"""The ``.lama`` reader: text to S-expressions to the model (LANGUAGE.md 1-3)."""

from lama.read.sexpr import (
    FeaturePath,
    Keyword,
    Node,
    Number,
    Separator,
    SList,
    String,
    Symbol,
    parse,
    to_text,
)

from lama.read import cell as _cell  # noqa: E402,F401  (registers the cell's forms)
from lama.read.model import Model, load, loads  # noqa: E402

__all__ = [
    "Model",
    "load",
    "loads",
    "FeaturePath",
    "Keyword",
    "Node",
    "Number",
    "SList",
    "Separator",
    "String",
    "Symbol",
    "parse",
    "to_text",
]
