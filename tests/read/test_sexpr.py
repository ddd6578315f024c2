"""The S-expression reader and printer (LANGUAGE.md 1; lama.read.sexpr).

A table of reader cases in the style of Norvig's lispytest: source text and the
nodes it must read as, and source text and the error it must raise, with the
error's exact line and column.  Then a Hypothesis round trip of the printer.
"""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lama.errors import LamaError, LamaSyntaxError, LamaUserError, SourceSpan
from lama.read import sexpr
from lama.read.sexpr import (
    FeaturePath,
    Keyword,
    Number,
    Separator,
    SList,
    String,
    Symbol,
    parse,
    to_text,
)

S, K, N, Str, L, P = Symbol, Keyword, Number, String, SList, FeaturePath
SEP = Separator()


def lst(*items):
    return SList(tuple(items))


def path(*names):
    return FeaturePath(tuple(Symbol(n) for n in names))


# --- source text -> expected top-level nodes ---------------------------------------------
READ_CASES = [
    # symbols are upper-cased
    ("bar", (S("BAR"),)),
    ("Shaft-End-Cyl", (S("SHAFT-END-CYL"),)),
    ("PI/2", (S("PI/2"),)),
    ("-PI/2", (S("-PI/2"),)),
    ("-", (S("-"),)),
    ("+", (S("+"),)),
    ("*", (S("*"),)),
    ("/", (S("/"),)),
    ("ALIGNED&CENTERED", (S("ALIGNED&CENTERED"),)),
    ("12abc", (S("12ABC"),)),
    ("1e", (S("1E"),)),
    (".e3", (S(".E3"),)),
    ("a:b", (S("A:B"),)),
    # keywords and the lone separator
    ("obj1:", (K("OBJ1"),)),
    ("SUCH-THAT:", (K("SUCH-THAT"),)),
    ("such-that", (S("SUCH-THAT"),)),
    (":", (SEP,)),
    ("(DROP : (DROP-INTO PEG HOLE) SUCH-THAT x)",
     (lst(S("DROP"), SEP, lst(S("DROP-INTO"), S("PEG"), S("HOLE")), S("SUCH-THAT"), S("X")),)),
    ("x: : y:", (K("X"), SEP, K("Y"))),
    # strings keep their case and decode their escapes
    ('"abc"', (Str("abc"),)),
    ('"Mixed Case ; not a comment"', (Str("Mixed Case ; not a comment"),)),
    ('"a\\"b"', (Str('a"b'),)),
    ('"back\\\\slash"', (Str("back\\slash"),)),
    ('"line\\nbreak\\ttab"', (Str("line\nbreak\ttab"),)),
    ('"raw\nnewline"', (Str("raw\nnewline"),)),
    ('"(not [a list])"', (Str("(not [a list])"),)),
    ('""', (Str(""),)),
    ('a"b"c', (S("A"), Str("b"), S("C"))),
    # numbers: ints stay ints, the rest are floats
    ("0", (N(0),)),
    ("42", (N(42),)),
    ("-7", (N(-7),)),
    ("+3", (N(3),)),
    ("0.", (N(0.0),)),
    ("-.5", (N(-0.5),)),
    (".25", (N(0.25),)),
    ("1e3", (N(1000.0),)),
    ("1.5e-2", (N(0.015),)),
    ("2E+2", (N(200.0),)),
    ("0.466", (N(0.466),)),
    # comments run to the end of the line
    ("; only a comment", ()),
    ("a ; comment (with [brackets\nb", (S("A"), S("B"))),
    ("a;b\nc", (S("A"), S("C"))),
    ("(a ; ) not a closer\n b)", (lst(S("A"), S("B")),)),
    ("", ()),
    ("   \n\t  ", ()),
    # feature paths
    ("[ROD PIN-END-HOLE]", (path("ROD", "PIN-END-HOLE"),)),
    ("[rod bar back]", (path("ROD", "BAR", "BACK"),)),
    ("[A]", (path("A"),)),
    ("[ A  B\n C ]", (path("A", "B", "C"),)),
    # lists, nested, and several forms
    ("()", (lst(),)),
    ("(a (b (c [D E])) \"s\" 1 2.5)",
     (lst(S("A"), lst(S("B"), lst(S("C"), path("D", "E"))), Str("s"), N(1), N(2.5)),)),
    ("(a)(b)", (lst(S("A")), lst(S("B")))),
    ("(LINK SHAFT-END-CYL BAR (OFFSET 0.0 0.0 0.466) (ANGLES 0.0 PI/2 0.0))",
     (lst(S("LINK"), S("SHAFT-END-CYL"), S("BAR"),
          lst(S("OFFSET"), N(0.0), N(0.0), N(0.466)),
          lst(S("ANGLES"), N(0.0), S("PI/2"), N(0.0))),)),
]


@pytest.mark.parametrize("text, expected", READ_CASES, ids=[repr(c[0]) for c in READ_CASES])
def test_reads(text, expected):
    assert parse(text, "t.lama") == expected


@pytest.mark.parametrize(
    "text, kind",
    [("42", int), ("-7", int), ("+3", int), ("0.", float), ("-.5", float), ("1e3", float), ("3.0", float)],
)
def test_number_types(text, kind):
    (node,) = parse(text)
    assert type(node.value) is kind


def test_symbol_is_not_a_string_nor_a_keyword():
    assert Symbol("A") != String("A")
    assert Symbol("A") != Keyword("A")
    assert parse("a") != parse('"A"')


def test_slist_head_and_feature_path_names():
    (form,) = parse("(link a b)")
    assert form.head == "LINK"
    assert lst().head is None
    assert lst(N(1), S("A")).head is None
    (p,) = parse("[rod small-end-hole]")
    assert p.names == ("ROD", "SMALL-END-HOLE")


# --- source text -> error at (line, column) ---------------------------------------------------
ERROR_CASES = [
    # name, text, line, column, a piece of the message
    ("unbalanced (", "(a b", 1, 1, "expected ')' to close this '(', found the end of the file"),
    ("unbalanced ( on line 3", "(a)\n\n  (OBJECT (TYPE RECT)", 3, 3, "found the end of the file"),
    ("innermost unclosed (", "(a\n  (b [C]", 2, 3, "expected ')'"),
    ("unbalanced [", "[A B", 1, 1, "expected ']' to close this '['"),
    ("stray )", "a )", 1, 3, "found an unmatched ')'"),
    ("stray ) after a form", "(a b))", 1, 6, "unmatched ')'"),
    ("stray ]", "\n   ]", 2, 4, "unmatched ']'"),
    ("mismatched ( ]", "(a ]", 1, 4, "expected ')' to close the '(' at line 1, column 1, found ']'"),
    ("mismatched [ )", "(x\n [A B)", 2, 6, "expected ']' to close the '[' at line 2, column 2, found ')'"),
    ("unterminated string", '(a "abc', 1, 4, "expected a closing '\"'"),
    ("unterminated string, escaped quote", '"x\\"', 1, 1, "found the end of the file"),
    ("unterminated multi-line string", '(a\n  "abc\ndef)', 2, 3, "closing '\"'"),
    ("empty []", "(ALIAS P Q [])", 1, 12, "found []"),
    ("number in a feature path", "[A 1 B]", 1, 4, "expected a name in the feature path, found 1"),
    ("float in a feature path", "\n  [ROD BAR 0.5]", 2, 12, "found 0.5"),
    ("string in a feature path", '[A "s"]', 1, 4, 'found "s"'),
    ("list in a feature path", "[A (B)]", 1, 4, "found (B)"),
    ("keyword in a feature path", "[A B:]", 1, 4, "found B:"),
    ("bad keyword", "a:b:", 1, 1, "expected a keyword NAME:"),
    ("double colon", "  ::", 1, 3, "keyword"),
]


@pytest.mark.parametrize("name, text, line, column, message", ERROR_CASES, ids=[c[0] for c in ERROR_CASES])
def test_syntax_errors(name, text, line, column, message):
    with pytest.raises(LamaSyntaxError) as info:
        parse(text, "bad.lama")
    e = info.value
    assert isinstance(e, LamaUserError) and isinstance(e, LamaError)
    assert (e.span.file, e.span.line, e.span.column) == ("bad.lama", line, column)
    assert message in e.message
    rendered = e.render()
    assert rendered.startswith(f"bad.lama:{line}:{column}: ")
    assert str(e) == rendered
    # The source line, then a caret under the error's first character.
    source_line = text.split("\n")[line - 1]
    render_lines = rendered.split("\n")
    assert render_lines[1] == "    " + source_line
    caret = render_lines[2]
    assert re.fullmatch(r" *\^+", caret)
    assert caret.index("^") == 4 + column - 1


def test_caret_spans_the_whole_bad_token():
    with pytest.raises(LamaSyntaxError) as info:
        parse("(x [A 123 B])", "f.lama")
    assert info.value.render().split("\n")[2] == "    " + " " * 6 + "^^^"


def test_empty_feature_path_caret_covers_the_brackets():
    with pytest.raises(LamaSyntaxError) as info:
        parse("[]", "f.lama")
    assert info.value.render() == (
        "f.lama:1:1: expected a feature path [PART MEMBER FEATURE], found []\n    []\n    ^^"
    )


def test_error_after_form_feed_shows_the_right_line():
    # A form feed (^L, the page break of old Lisp sources) is not a line break
    # for the line counter; the line shown with the caret must be the line the
    # error is on.
    text = "(A\x0c B)\n  )"
    with pytest.raises(LamaSyntaxError) as info:
        parse(text, "ff.lama")
    e = info.value
    assert (e.span.line, e.span.column) == (2, 3)
    assert e.render().split("\n")[1] == "      )"


def test_crlf_line_endings():
    text = "(a\r\n b)\r\n)"
    with pytest.raises(LamaSyntaxError) as info:
        parse(text, "crlf.lama")
    assert (info.value.span.line, info.value.span.column) == (3, 1)
    assert parse("(a\r\n b)\r\n", "crlf.lama") == (lst(S("A"), S("B")),)


# --- positions ------------------------------------------------------------------------------
def test_spans_of_nodes():
    text = "(OBJECT (NAME bar))\n  [ROD X] \"s\"\nkw:"
    form, fp, s, kw = parse(text, "pos.lama")
    assert (form.span.file, form.span.line, form.span.column) == ("pos.lama", 1, 1)
    assert (form.span.end_line, form.span.end_column) == (1, 20)
    name_form = form.items[1]
    assert (name_form.span.line, name_form.span.column) == (1, 9)
    bar = name_form.items[1]
    assert (bar.span.line, bar.span.column, bar.span.end_column) == (1, 15, 18)
    assert bar.span.text == "(OBJECT (NAME bar))"
    assert (fp.span.line, fp.span.column) == (2, 3)
    assert (fp.items[1].span.line, fp.items[1].span.column) == (2, 8)
    assert (s.span.line, s.span.column) == (2, 11)
    assert (kw.span.line, kw.span.column) == (3, 1)


def test_positions_are_not_part_of_equality():
    a = parse("(a [B C] 1 \"s\" k: :)", "one.lama")
    b = parse("\n\n   (A\n [b   c]   1\n\"s\" K:\n :)", "two.lama")
    assert a == b
    assert hash(a) == hash(b)
    assert a[0].span != b[0].span
    assert Symbol("A", SourceSpan("x", 1, 1)) == Symbol("A", SourceSpan("y", 9, 9))
    assert Number(1, SourceSpan("x", 1, 1)) == Number(1)
    assert Separator(SourceSpan("x", 3, 4)) == Separator()


# --- the printer ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "node, text",
    [
        (S("BAR"), "BAR"),
        (K("SUCH-THAT"), "SUCH-THAT:"),
        (SEP, ":"),
        (N(3), "3"),
        (N(-0.5), "-0.5"),
        (N(1e-7), "1e-07"),
        (Str('a"b\\c\nd'), '"a\\"b\\\\c\\nd"'),
        (lst(), "()"),
        (lst(S("A"), lst(N(1), path("B", "C"))), "(A (1 [B C]))"),
        (path("ROD", "PIN-END-HOLE"), "[ROD PIN-END-HOLE]"),
    ],
)
def test_to_text(node, text):
    assert to_text(node) == text
    assert parse(text) == (node,)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, 5e-324, -1e-310])
def test_to_text_refuses_non_finite_numbers(value):
    # ... and subnormal ones: the reader would not read them back.
    with pytest.raises(ValueError):
        to_text(Number(value))


def test_to_text_refuses_non_nodes():
    with pytest.raises(TypeError):
        to_text("A")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        to_text(Number(True))


# --- Hypothesis round trip ------------------------------------------------------------------
_SYMBOL_CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-+*/<>=!?&%$._'#@^~|{},`:ÄÉØÞ"


def _readable_symbol(name: str) -> bool:
    return (
        name.upper() == name
        and not sexpr._INT.match(name)
        and not sexpr._FLOAT.match(name)
        and not name.endswith(":")
    )


symbols = st.text(_SYMBOL_CHARS, min_size=1, max_size=12).filter(_readable_symbol).map(Symbol)
keywords = (
    st.text(_SYMBOL_CHARS.replace(":", ""), min_size=1, max_size=12)
    .filter(lambda n: n.upper() == n)
    .map(Keyword)
)
numbers = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=False),
).map(Number)
strings = st.text(st.one_of(st.characters(), st.sampled_from('"\\\n\t;()[]')), max_size=20).map(String)
separators = st.just(Separator())
feature_paths = st.lists(symbols, min_size=1, max_size=4).map(lambda xs: FeaturePath(tuple(xs)))
atoms = st.one_of(symbols, keywords, numbers, strings, separators, feature_paths)
nodes = st.recursive(
    atoms, lambda children: st.lists(children, max_size=5).map(lambda xs: SList(tuple(xs))), max_leaves=25
)


def _same_types(a, b) -> bool:
    """Equality that also tells an int from a float."""
    if type(a) is not type(b):
        return False
    if isinstance(a, Number):
        return type(a.value) is type(b.value) and a.value == b.value
    if isinstance(a, (SList, FeaturePath)):
        return len(a.items) == len(b.items) and all(_same_types(x, y) for x, y in zip(a.items, b.items))
    return a == b


@settings(max_examples=250)
@given(nodes)
def test_round_trip(node):
    text = to_text(node)
    back = parse(text, "rt.lama")
    assert back == (node,)
    assert _same_types(back[0], node)


@settings(max_examples=80)
@given(st.lists(nodes, max_size=4))
def test_round_trip_of_several_forms_with_comments(forms):
    text = "; header\n" + "\n; between\n".join(to_text(f) for f in forms) + "\n; trailer"
    assert parse(text) == tuple(forms)


@settings(max_examples=80)
@given(st.text(st.sampled_from("abcXYZ-12.e:;[]()\" \n\\"), max_size=30))
def test_reader_raises_only_syntax_errors(text):
    # Whatever the text, the reader answers nodes or a located LamaSyntaxError.
    try:
        result = parse(text, "fuzz.lama")
    except LamaSyntaxError as e:
        assert e.span is not None and e.span.file == "fuzz.lama"
        assert 1 <= e.span.line <= text.count("\n") + 1
        assert e.render().startswith(f"fuzz.lama:{e.span.line}:{e.span.column}: ")
    else:
        assert isinstance(result, tuple)
