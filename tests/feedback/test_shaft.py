"""lama compile on a plan nobody tuned it to (issue 12, "a second plan"): a shaft into a bearing.

tests/feedback/data/shaft: a steel shaft (radius 4 mm, 36 mm) held in the hand, into a blind
bore (radius 4.0127 mm, 14 mm deep; 0.0127 mm = 0.0005 in of radial clearance) that opens off
the centre of the +x face of a housing clamped in a vise at (150, -100) mm; lengths in MM, the
shaft going in along -x (the reference frame turned half a turn from Inoue's).  Its numbers
below are worked by hand from the cell.  tests/feedback/data/shaft-loose: the same with a
4.5 mm bore, whose clearance exceeds every positioning error: the guarded straight insertion
is chosen, and its program does not assemble the tight bearing (the choice matters).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.feedback.compile import compile_plan
from lama.llama import read_program, to_text
from lama.llama import tree as T
from lama.read import load
from lama.sim.start import Sampling
from lama.units import LENGTH_UNITS, OUNCE
from lama.verify.trial import Goal, Trial, run_trial

DATA = Path(__file__).resolve().parent / "data"
TIGHT, LOOSE = DATA / "shaft", DATA / "shaft-loose"
MM = LENGTH_UNITS["MM"]
GOAL = Goal(Relation("FITS-IN", (Ref(("SHAFT",)), Ref(("BEARING", "BORE")))), "(FITS-IN [SHAFT] [BEARING BORE])")

# --- the cell, by hand (mm, rad) ---
R_PEG, R_HOLE, DEPTH, TIP, LEVER = 4.0, 4.0127, 14.0, 3.0, 195.0 - 162.0
ACC, POS, ANG = 0.1, 0.08, math.radians(0.3)
TILT = 0.1


def lateral_error(r_hole: float) -> float:
    """ACCURACY + sqrt(2) POSITION + ANGLE x (the housing's centre to the mouth's centre, (9, 5, 4)
    mm, plus the bore's radius): docs/plans.md's LATERAL-ERROR."""
    return ACC + math.sqrt(2.0) * POS + ANG * (math.sqrt(9 ** 2 + 5 ** 2 + 4 ** 2) + r_hole)


def world_of(folder: Path):
    model = load(folder / "cell.lama")
    return build_world(model.cell, dict(model.parts))[0]


@pytest.fixture(scope="module")
def tight():
    return compile_plan(TIGHT / "plan.lama")


@pytest.fixture(scope="module")
def loose():
    return compile_plan(LOOSE / "plan.lama")


def _d(compiled, at_, name):
    return next(d for a, d in compiled.steps[0].instance.decisions if a == at_ and d.name == name)


def _mm(v: float) -> float:
    return v / MM


def test_the_tight_bearing_takes_peg_in_hole_in_its_own_frame_and_unit(tight):
    s = tight.steps[0]
    assert s.step == "(SHAFT-INTO-BEARING SEAT)"
    assert [(n, ok) for n, ok, _ in s.choice.considered] == [("STRAIGHT-INSERT", False), ("PEG-IN-HOLE", True)]
    ref = s.instance.reference
    assert [_mm(v) for v in ref.frame.translation] == pytest.approx([159.0, -95.0, 37.0], abs=1e-9)
    assert ref.axis("X") == pytest.approx([-1.0, 0.0, 0.0], abs=1e-12)  # into the bore, along -x
    assert ref.axis("Z") == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)
    g = s.instance.geometry
    assert _mm(g.clearance) == pytest.approx(0.0127, abs=1e-9)
    assert _mm(g.lateral_error) == pytest.approx(lateral_error(R_HOLE), abs=1e-9)
    assert (_mm(g.depth), _mm(g.tip_distance), _mm(g.lever)) == pytest.approx((DEPTH, TIP, LEVER), abs=1e-9)
    assert tight.unit == "MM" and tight.text.startswith("(UNITS MM)")
    assert "(REFF (MM (159.0 -95.0 37.0))" in tight.text


def test_the_tight_bearings_numbers_are_the_hand_worked_ones(tight):
    e = lateral_error(R_HOLE)
    # DROP SHIFT: the tilt about the hand's axis, LEVER behind the front, puts the front's centre
    # y_tip across and its leading corner y_tip - r cos(tilt); the legal shift is (a) sg(y_tip + s) >= e,
    # (b) |corner + s| <= r_hole - e, (c) sg s <= -e; its midpoint.
    y_tip = LEVER * math.sin(TILT)
    corner = y_tip - R_PEG * math.cos(TILT)
    lo = max(e - y_tip, -(R_HOLE - e) - corner)
    hi = min(-e, (R_HOLE - e) - corner)
    assert _mm(_d(tight, "DROP SHIFT", "distance").value) == pytest.approx(0.5 * (lo + hi), abs=1e-6)
    # MATE: the probes reach the wall by r_hole + e, the second twice that across
    assert _mm(_d(tight, "MATE EDGE+", "distance").value) == pytest.approx(R_HOLE + e, abs=1e-9)
    assert _mm(_d(tight, "MATE EDGE-", "distance").value) == pytest.approx(-2 * (R_HOLE + e), abs=1e-9)
    assert _mm(_d(tight, "MATE SAVE2", "hooked room").value) == pytest.approx(0.0127, abs=1e-9)
    # PUSH: the depth, the tilted rim and the turn's sweep, and the error
    out = R_PEG * math.sin(TILT) + LEVER * (1 - math.cos(TILT))
    assert _mm(_d(tight, "INSERT PUSH", "distance").value) == pytest.approx(DEPTH + out + e, abs=1e-9)
    # the landing: past the last possible desired contact, with the housing, by the accuracy
    (h,) = [h for a, h in tight.steps[0].instance.histories if a == "DROP LANDING"]
    (c,) = h.desired
    assert c.world == "BEARING" and c.earliest < TIP * MM < c.latest
    assert _mm(_d(tight, "DROP LANDING", "distance").value) == pytest.approx(_mm(c.latest) + ACC, abs=1e-9)
    # the thresholds: the sensing floor is 10 x the sensor's 0.02 N bias above the shaft's weight
    # (steel, 7850 kg/m^3: 0.139 N; the planner weighs the convex pieces, whose polygon lies within
    # 1 um of the true cylinder: 3e-4 less here), 0.339 N: under 4 oz, so DETECT-CONTACT is the
    # thesis's 1.112 N and PROBE-FORCE its half; CONTACT-FORCE (a quarter, 0.278 N) is raised to
    # the floor; the landing finds the mouth's edge with PROBE-FORCE
    weight = 7850.0 * math.pi * (R_PEG * MM) ** 2 * 36 * MM * 9.80665
    floor = 10 * 0.02 + weight
    th = tight.steps[0].instance.thresholds
    assert th.value("DETECT-CONTACT") == pytest.approx(4 * OUNCE, rel=1e-12) and floor < 1.112
    assert th.value("PROBE-FORCE") == pytest.approx(0.5 * th.value("DETECT-CONTACT"), rel=1e-12)
    assert th.value("LANDING-FORCE") == th.value("PROBE-FORCE")
    assert th.value("CONTACT-FORCE") == pytest.approx(floor, rel=5e-4) and floor > 0.25 * 1.112
    assert th.value("INSERT-FORCE") == pytest.approx(3 * th.value("DETECT-CONTACT"), rel=1e-12)
    # the landing guards every translational force: the rim on the mouth's edge pushes back across x
    landing = [e for e in tight.program.defuns()["DROP-INTO"].body if isinstance(e, T.Motion) and e.axis == "X"]
    assert len(landing) == 1 and {t.force for t in landing[0].condition.items} == {"XFORCE", "YFORCE", "ZFORCE"}


def test_the_loose_bearing_takes_the_straight_insertion(loose):
    s = loose.steps[0]
    assert s.choice.expansion.name == "STRAIGHT-INSERT" and s.choice.applies
    assert set(loose.program.defuns()) == {"STRAIGHT-INSERT", "PUSH-INTO"}
    e = lateral_error(4.5)
    assert _mm(s.instance.geometry.lateral_error) == pytest.approx(e, abs=1e-9)
    # ENTER: the midpoint of [tip + e, tip + depth - e]; PUSH: the rest of the depth and the error
    assert _mm(_d(loose, "ENTER", "distance").value) == pytest.approx(TIP + DEPTH / 2, abs=1e-9)
    assert _mm(_d(loose, "INSERT PUSH", "distance").value) == pytest.approx(DEPTH / 2 + e, abs=1e-9)
    (h,) = [h for a, h in s.instance.histories if a == "ENTER"]
    assert h.contacts == ()  # the clearance exceeds every error: nothing can be met on the way in
    enter = loose.program.defuns()["STRAIGHT-INSERT"].body[0]
    assert isinstance(enter, T.Motion) and enter.axis == "X" and enter.condition.threshold == T.Var("EMERGENCY-STOP")
    assert not [n for n in T.walk(loose.program.defuns()["STRAIGHT-INSERT"]) if isinstance(n, T.Motion) and n.axis == "R"]


@pytest.mark.parametrize("name", ["tight", "loose"])
def test_every_motion_is_bounded_and_the_text_reads_back(name, request):
    c = request.getfixturevalue(name)
    assert read_program(to_text(c.program)) == c.program
    motions = [n for f in c.program.forms for n in T.walk(f) if isinstance(n, T.Motion)]
    assert len(motions) == len(c.bounds) and all(0 < b <= 19.2 + 1e-9 for _, b in c.bounds)
    for a, o in c.generated.origins:
        assert o.plan_step == "(SHAFT-INTO-BEARING SEAT)" and o.plan_span is not None


@pytest.mark.parametrize("folder", [TIGHT, LOOSE], ids=["tight", "loose"])
def test_the_compiled_program_assembles_on_the_kinematic_backend(folder, tight, loose):
    c = tight if folder == TIGHT else loose
    world = world_of(folder)
    runs = [(0, Sampling.none())] + [(seed, Sampling()) for seed in range(10)]
    failed = []
    for seed, sampling in runs:
        r = run_trial(Trial(c.program, world, (GOAL,), backend="kinematic", seed=seed, sampling=sampling, unit="MM"))
        if not r.assembled:
            failed.append((seed, r.outcome, r.message))
    assert not failed


def test_the_straight_program_does_not_assemble_the_tight_bearing(loose):
    """The choice matters: the straight insertion meets the housing's face when the error exceeds
    the clearance (the sampled starts), though it goes in at the nominal one."""
    world = world_of(TIGHT)
    outcomes = [run_trial(Trial(loose.program, world, (GOAL,), backend="kinematic", seed=seed, sampling=Sampling(),
                                unit="MM")).assembled for seed in (1, 2, 3)]
    assert outcomes == [False, False, False]


def test_the_tight_program_assembles_on_the_physical_backend(tight):
    world = world_of(TIGHT)
    clearance = 0.0127 * MM
    r = run_trial(Trial(tight.program, world, (GOAL,), backend="physics", seed=3, unit="MM",
                        max_penetration=0.2 * clearance))
    assert r.assembled, (r.outcome, r.message)
    assert r.penetration_between_parts < 0.2 * clearance
