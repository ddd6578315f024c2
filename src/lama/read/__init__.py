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
from lama.read.model import FORMS, Model, load, loads

__all__ = [
    "FORMS",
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
