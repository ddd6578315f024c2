"""A plan checked against its cell before anything is planned (LANGUAGE.md 6).

:func:`check_plan` walks the plan's steps in order, tracking what the hand
holds, what the vise clamps and which parts earlier INSERTs and PUSH-INTOs
have put together (:class:`HoldState`; at the start from the cell's
``(HELD-BY HAND)`` and ``(CLAMPED-BY VISE)``), and refuses the first step
that cannot start with a :class:`lama.errors.LamaModelError` at its place
("expected ..., found ..."):

- a path that names nothing in the cell (every OBJ, OBJ1, OBJ2 and every path
  of a SUCH-THAT), an OBJ1 that is not a solid, an OBJ2 that is not a hole;
- GRASP of a part already held, or with the hand holding another;
- UNGRASP, PLACE, PLACE-IN-VISE or REMOVE-FROM-VISE of a part the hand does
  not hold;
- INSERT or PUSH-INTO with neither the peg nor the hole held (nor a part
  assembled with one of them: holding the piston moves the pin inside it,
  fig. 1.8);
- PLACE-IN-VISE with no VISE or the vise occupied; REMOVE-FROM-VISE of a part
  that is not clamped (nor assembled with the part that is: fig. 1.8 takes the
  piston out, its pin clamped);
- STRATEGY: naming a strategy the plan does not know, or one whose arguments
  do not match the step's operands in number or TYPE.

The rules of a step's effect: GRASP: the hand holds the part.  UNGRASP: it
holds nothing.  PLACE and PLACE-IN-VISE leave the part in the hand until its
UNGRASP (fig. 1.8: PLACE-IN-VISE, then UNGRASP); PLACE-IN-VISE clamps it.
REMOVE-FROM-VISE unclamps.  INSERT and PUSH-INTO join the peg's and the
hole's parts into one assembly.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from lama.constraints.relations import Ref, Relation
from lama.errors import LamaModelError
from lama.spatial.world import World
from lama.strategy.choose import operand_types
from lama.strategy.plan import Grasp, Insert, Place, PlaceInVise, Plan, PlanStep, PushInto, RemoveFromVise, Ungrasp


@dataclass(frozen=True)
class HoldState:
    """What holds what before a step: the part the hand ``held`` and the one the
    vise ``clamped`` (None: nothing), with where each began (``since``: a step's
    name, or the cell), and the ``assemblies``: sets of parts put together."""

    held: str | None = None
    clamped: str | None = None
    held_since: str = ""
    clamped_since: str = ""
    assemblies: tuple[frozenset[str], ...] = field(default=())

    def group(self, part: str) -> frozenset[str]:
        for g in self.assemblies:
            if part in g:
                return g
        return frozenset((part,))

    def joined(self, a: str, b: str) -> "HoldState":
        ga, gb = self.group(a), self.group(b)
        rest = tuple(g for g in self.assemblies if g not in (ga, gb))
        return replace(self, assemblies=rest + (ga | gb,))


def start_state(world: World) -> HoldState:
    """The holding state the cell starts in: its (HELD-BY HAND), (CLAMPED-BY
    VISE), and parts attached to other parts."""
    state = HoldState()
    for name, placed in world.parts.items():
        if placed.holder == "HAND":
            state = replace(state, held=name, held_since="the start (the cell's HELD-BY HAND)")
        elif placed.holder == "VISE":
            state = replace(state, clamped=name, clamped_since="the start (the cell's CLAMPED-BY VISE)")
        elif placed.holder is not None and placed.holder in world.parts:
            state = state.joined(name, placed.holder)
    return state


def _err(message: str, ref_or_span) -> LamaModelError:
    span = ref_or_span.span if isinstance(ref_or_span, (Ref, Relation, PlanStep)) else ref_or_span
    return LamaModelError(message, span)


def _resolve(world: World, ref: Ref):
    try:
        return world.resolve(ref.path)
    except LamaModelError as e:
        raise e.located(ref.span) from None


def _check_relation(world: World, rel: Relation) -> None:
    for r in rel.refs():
        _resolve(world, r)


def _part(world: World, ref: Ref, what: str) -> str:
    name = ref.path[0]
    if name not in world.parts:
        if name in world.fixtures:
            raise _err(f"expected a part of the cell {what}, found {name}, a fixture", ref)
        raise _err(f"expected a part of the cell {what}, found {name}; parts: {', '.join(world.parts) or 'none'}", ref)
    _resolve(world, ref)
    return name


def _peg(world: World, ref: Ref, key: str) -> None:
    r, _ = _resolve(world, ref)
    if r.feature is not None:
        raise _err(f"expected {key}: to name a solid (a part or one of its objects), found the feature {ref}", ref)
    if r.obj is not None and r.obj.negative:
        raise _err(f"expected {key}: to name the solid inserted (the peg), found {ref}, a {r.obj.primitive.type_name}", ref)


def _hole(world: World, ref: Ref, key: str) -> None:
    r, _ = _resolve(world, ref)
    kind = r.feature.name + " feature" if r.feature is not None else (
        r.obj.primitive.type_name if r.obj is not None else "whole part")
    if r.feature is not None or r.obj is None or not r.obj.negative:
        raise _err(f"expected {key}: to name a hole (a CYL-HOLE or RECT-HOLE), found {ref}, a {kind}", ref)


def _holding(state: HoldState) -> str:
    return "the hand empty" if state.held is None else f"it holding {state.held} (since {state.held_since})"


def _check_strategy(plan: Plan, step: PlanStep, world: World) -> None:
    if step.strategy is None:
        return
    s = plan.strategies.get(step.strategy)
    if s is None:
        raise _err(
            f"expected a defined strategy after STRATEGY:, found {step.strategy}; "
            f"strategies: {', '.join(sorted(plan.strategies)) or 'none'}",
            step.strategy_span,
        )
    ops = step.operands()
    if len(ops) != len(s.params):
        raise _err(
            f"expected a strategy of {len(ops)} argument{'s' if len(ops) != 1 else ''} for {step.operator}, found "
            f"{s.name} ({' '.join(s.params)})",
            step.strategy_span,
        )
    for param, refs in zip(s.params, ops):
        admits = s.type_of(param)
        for r in refs:
            mine = operand_types(world, r)
            if not any(t in admits for t in mine):
                raise _err(
                    f"expected a strategy whose {param} admits {r}, a {mine[0]}, found {s.name}, whose {param} is a "
                    f"{' or '.join(admits)}",
                    step.strategy_span,
                )


def step_states(plan: Plan, world: World) -> tuple[HoldState, ...]:
    """The holding state before each step and after the last (one more than
    the steps); raises as :func:`check_plan` does."""
    state = start_state(world)
    states = [state]
    for step in plan.steps:
        state = _step(plan, step, world, state)
        states.append(state)
    return tuple(states)


def check_plan(plan: Plan, world: World) -> None:
    """Raise a positioned :class:`LamaModelError` for the first step of ``plan``
    that cannot start in ``world`` (the cell of
    :func:`lama.constraints.placement.build_world`), given what the steps before
    it did."""
    step_states(plan, world)


def _step(plan: Plan, step: PlanStep, world: World, state: HoldState) -> HoldState:
    since = f"step {step.index}" + (f" ({step.tag})" if step.tag else "")
    if isinstance(step, (Insert, PushInto)):
        _peg(world, step.peg, "OBJ1")
        holes = (step.hole,) if isinstance(step, Insert) else step.holes
        for h in holes:
            _hole(world, h, "OBJ2")
    else:
        _part(world, step.obj, f"to {step.operator}")
    if step.such_that is not None:
        _check_relation(world, step.such_that)
    _check_strategy(plan, step, world)

    if isinstance(step, Grasp):
        name = step.obj.path[0]
        if state.held == name:
            raise _err(f"expected a part not held to GRASP, found {name} already held by the HAND (since {state.held_since})", step.obj)
        if state.held is not None:
            raise _err(f"expected the hand empty to GRASP {name}, found {_holding(state)}; UNGRASP it first", step.obj)
        return replace(state, held=name, held_since=since)
    if isinstance(step, (Ungrasp, Place, PlaceInVise, RemoveFromVise)):
        name = step.obj.path[0]
        if state.held != name:
            raise _err(f"expected {name} held by the HAND to {step.operator} it, found {_holding(state)}", step.obj)
        if isinstance(step, Ungrasp):
            return replace(state, held=None, held_since="")
        if isinstance(step, PlaceInVise):
            if world.vise is None:
                raise _err(f"expected a VISE in the cell to PLACE-IN-VISE {name}, found none", step.obj)
            if state.clamped is not None:
                raise _err(
                    f"expected the VISE empty to PLACE-IN-VISE {name}, found it clamping {state.clamped} "
                    f"(since {state.clamped_since})",
                    step.obj,
                )
            return replace(state, clamped=name, clamped_since=since)
        if isinstance(step, RemoveFromVise):
            if state.clamped is None or state.clamped not in state.group(name):
                found = "the VISE empty" if state.clamped is None else \
                    f"it clamping {state.clamped} (since {state.clamped_since}), not assembled with {name}"
                raise _err(f"expected {name} (or a part assembled with it) clamped in the VISE, found {found}", step.obj)
            return replace(state, clamped=None, clamped_since="")
        return state  # PLACE: the part stays in the hand until its UNGRASP
    # INSERT, PUSH-INTO
    holes = (step.hole,) if isinstance(step, Insert) else step.holes
    peg = step.peg.path[0]
    others = [h.path[0] for h in holes]
    for o, h in zip(others, holes):
        if o == peg:
            raise _err(f"expected the hole in a part other than the peg's, found {h} in {peg} itself", h)
    moving = set(state.group(peg)).union(*(state.group(o) for o in others))
    if state.held is None or state.held not in moving:
        names = " or ".join([peg] + list(dict.fromkeys(others)))
        raise _err(
            f"expected the HAND to hold {names} (or a part assembled with one) to {step.operator}, "
            f"found {_holding(state)}",
            step,
        )
    for o in others:
        state = state.joined(peg, o)
    return state
