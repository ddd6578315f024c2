"""The LLAMA printer: read(print(p)) == p, on examples and on generated programs."""

import re
from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from lama.llama import names as N
from lama.llama import read_program, to_text
from lama.llama import tree as T

FIG_5_12 = """
(SETQ DETECT-CONTACT (OUNCE 4))
(DEFUN DROP-INTO (PEG HOLE)
  (CHANGE R BY (RADIAN 0.1) WHILE (RFORCE < DETECT-CONTACT))
  (COND ((CONTACT? R 0.0 0.1) (ERROR "rotated into the hole's wall")))
  (CHANGE Y BY -0.05 WHILE (YFORCE < DETECT-CONTACT))
  (COND ((CONTACT? Y 0.0 -0.05) (ERROR "hit the pin before the shift ended")))
  (CHANGE X BY 0.35 WHILE (XFORCE < DETECT-CONTACT))
  (COND ((CONTACT? X 0.0 0.35)) (T (ERROR "no landing"))))
(DROP-INTO ARM TABLE)
"""


def _num_kinds(program):
    return [type(n.value) for f in program.forms for n in T.walk(f) if isinstance(n, T.Num)]


def test_fig_5_12_prints_in_its_layout_and_reads_back_equal():
    p = read_program(FIG_5_12)
    text = to_text(p)
    assert text.startswith("(UNITS INCH)\n(SETQ DETECT-CONTACT (OUNCE 4))\n\n(DEFUN DROP-INTO (PEG HOLE)\n  (CHANGE R BY")
    assert "\n  (COND ((CONTACT? X 0.0 0.35)) (T (ERROR \"no landing\"))))\n" in text
    again = read_program(text)
    assert again == p and _num_kinds(again) == _num_kinds(p)
    assert to_text(again) == text


def test_comments_are_printed_before_their_statements_and_ignored_on_reading():
    p = read_program("(DEFUN F () (CHANGE X BY 1) (SETQ A 1))")
    defun = p.forms[0]
    motion = replace(defun.body[0], comment="INSERT step 2\nachieves (FITS-IN PEG HOLE)")
    p2 = replace(p, forms=(replace(defun, body=(motion, defun.body[1]), comment="the strategy PEG-IN-HOLE"),))
    text = to_text(p2)
    assert "; the strategy PEG-IN-HOLE\n(DEFUN F ()\n  ; INSERT step 2\n  ; achieves (FITS-IN PEG HOLE)\n  (CHANGE X BY 1)" in text
    assert read_program(text) == p2 == p


def test_long_forms_break_and_still_read_back():
    clauses = " ".join(f"((CONTACT? X {i} {i + 1}) (ERROR \"a long message number {i}\"))" for i in range(6))
    p = read_program(f"(COND {clauses})")
    text = to_text(p)
    assert max(len(line) for line in text.splitlines()) <= 100
    assert text.count("\n") > 3
    assert read_program(text) == p


# --- generated programs ---------------------------------------------------------------------

_RESERVED = (
    N.SPECIAL_FORMS | set(N.BUILTINS) | N.UNIT_WRAPPERS | N.CONSTANTS | {"DEFUN", "PI", "BY", "TO", "WHILE", "WITH"}
)
names = st.from_regex(re.compile(r"[A-Z][A-Z0-9\-]{0,5}\?{0,1}", re.ASCII), fullmatch=True).filter(
    lambda s: s not in _RESERVED and not s.startswith("PI/")
)
numbers = st.one_of(
    st.integers(-10**6, 10**6).map(T.Num),
    st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=False, width=64).map(T.Num),
)
atoms = st.one_of(numbers, st.text(max_size=8).map(T.Str), st.booleans().map(T.Bool), names.map(T.Var))
units = st.sampled_from(sorted(N.UNIT_WRAPPERS))
axes = st.sampled_from(sorted(N.AXIS_NAMES))
forces = st.sampled_from(sorted(N.FORCE_NAMES))


@st.composite
def force_tests(draw, op=None):
    return T.ForceTest(draw(forces), op or draw(st.sampled_from(N.FORCE_OPS)), draw(atoms))


@st.composite
def force_conditions(draw, depth=2):
    if depth == 0 or draw(st.booleans()):
        return draw(force_tests())
    kind = draw(st.sampled_from(("AND", "OR", "NOT")))
    if kind == "NOT":
        return T.ForceNot(draw(force_conditions(depth - 1)))
    items = tuple(draw(st.lists(force_conditions(depth - 1), min_size=1, max_size=3)))
    return (T.ForceAnd if kind == "AND" else T.ForceOr)(items)


@st.composite
def motions(draw, depth):
    verb = draw(st.sampled_from(("CHANGE", "MOVE")))
    axis = draw(axes)
    mode = draw(st.sampled_from((None, "WHILE", "WITH")))
    condition = None
    amount = draw(exprs(depth - 1, None))
    if mode == "WHILE":
        condition = draw(force_conditions())
    elif mode == "WITH":
        fs = draw(st.lists(forces, min_size=1, max_size=3, unique_by=N.canonical_force))
        tests = tuple(T.ForceTest(f, "=", draw(atoms)) for f in fs)
        condition = tests[0] if len(tests) == 1 and draw(st.booleans()) else T.ForceAnd(tests)
        own = N.AXIS_FORCE[N.canonical_axis(axis)]
        if own in [N.canonical_force(f) for f in fs] and draw(st.booleans()):
            amount = None
    return T.Motion(verb, axis, amount, mode, condition)


@st.composite
def exprs(draw, depth=3, tags=None):
    """An expression; ``tags``: the innermost PROG's tags (None outside a PROG)."""
    if depth <= 0:
        return draw(atoms)
    kinds = ["atom", "quantity", "vector", "call", "builtin", "andor", "setq", "cond", "motion", "simult",
             "contact", "gethf", "error", "prog"]
    if tags is not None:
        kinds += ["go", "return"]
    kind = draw(st.sampled_from(kinds))
    sub = exprs(depth - 1, tags)
    if kind == "atom":
        return draw(atoms)
    if kind == "quantity":
        return T.Quantity(draw(units), draw(sub))
    if kind == "vector":
        first = draw(st.one_of(numbers, exprs(depth - 1, tags).filter(lambda e: not isinstance(e, (T.Var, T.Str, T.Bool, T.Num)))))
        return T.QuantityVector(draw(units), (first, draw(sub), draw(sub)))
    if kind == "call":
        return T.Call(draw(names), tuple(draw(st.lists(sub, max_size=3))))
    if kind == "builtin":
        name = draw(st.sampled_from(sorted(N.BUILTINS)))
        least, most = N.BUILTINS[name]
        n = draw(st.integers(least, most if most is not None else least + 2))
        return T.Call(name, tuple(draw(sub) for _ in range(n)))
    if kind == "andor":
        return draw(st.sampled_from((T.And, T.Or)))(tuple(draw(st.lists(sub, max_size=3))))
    if kind == "setq":
        return T.SetQ(draw(names), draw(sub))
    if kind == "cond":
        clauses = draw(st.lists(st.tuples(sub, st.lists(sub, max_size=2)), max_size=3))
        return T.Cond(tuple(T.Clause(t, tuple(b)) for t, b in clauses))
    if kind == "motion":
        return draw(motions(depth))
    if kind == "simult":
        ms = draw(st.lists(motions(depth), min_size=1, max_size=3, unique_by=lambda m: N.canonical_axis(m.axis)))
        return T.Simult(tuple(ms))
    if kind == "contact":
        return T.Contact(draw(axes), draw(sub), draw(sub))
    if kind == "gethf":
        return T.GetHF(draw(st.sampled_from(sorted(N.READINGS))))
    if kind == "error":
        return T.Error(draw(st.one_of(st.none(), sub)))
    if kind == "go":
        return T.Go(draw(st.sampled_from(tags)))
    if kind == "return":
        return T.Return(draw(st.one_of(st.none(), sub)))
    # a PROG with its own tags
    variables = tuple(draw(st.lists(names, max_size=3, unique=True)))
    own = tuple(draw(st.lists(names, min_size=1, max_size=3, unique=True)))
    inner = exprs(depth - 1, own)
    body = [T.Tag(t) for t in own] + draw(st.lists(inner.filter(lambda e: not isinstance(e, T.Var)), max_size=3))
    body = draw(st.permutations(body))
    return T.Prog(variables, tuple(body))


@st.composite
def programs(draw):
    forms = []
    for _ in range(draw(st.integers(0, 4))):
        if draw(st.booleans()):
            params = tuple(draw(st.lists(names.filter(lambda n: n not in N.UNBINDABLE), max_size=3, unique=True)))
            forms.append(T.Defun(draw(names), params, tuple(draw(st.lists(exprs(3), max_size=3)))))
        else:
            forms.append(draw(exprs(3)))
    return T.Program(draw(st.sampled_from(N.PROGRAM_UNITS)), tuple(forms))


@settings(max_examples=300)
@given(programs())
def test_printing_and_reading_a_generated_program_gives_it_back(program):
    text = to_text(program)
    again = read_program(text)
    assert again == program
    assert _num_kinds(again) == _num_kinds(program)
    assert to_text(again) == text
