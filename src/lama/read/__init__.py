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

__all__ = [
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
