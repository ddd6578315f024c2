"""Cost of paths (lama.paths): a plain script, not a test.

    python benchmarks/bench_paths.py

Every figure is a ratio against a baseline measured in the same process: a
*discretised* check of the same straight segment with raw coal -- the hand and
its load (their true solids) put at poses spaced by the manipulator's
resolution (0.001 in, the bound lama.paths.tolerances.SWEEP_TURN_EXCESS puts on
a turning cover; R stepped so that no point moves further) and tested against
the cell's pieces in a ``coal.DynamicAABBTreeCollisionManager`` (touching is not
colliding: a security margin of ``-OVERLAP_EPS``).  That is what a checker that
samples instead of sweeping needs for the same guarantee.

1. Straight-segment checks (IV.7.1): ``check_segment`` (all collisions, bounds
   boxes) and ``segment_blocker`` (first collision) against the baseline, on a
   blocked segment, a clear one and a clear turning one, in the piston cell
   (the rod of IV.8 in the hand) and in the cluttered cell (a puck in the hand);
   the verdicts must agree.
2. Planning (IV.7.2): ``plan_path`` with rise-above first (RRT-Connect where it
   fails) and with RRT-Connect alone, on IV.8, the rod over the vise, the puck
   into a chimney among the blocks and to an open spot, and the peg out of its
   bore; five seeds each; time in units of the baseline's check of the
   straight segment, motion checks spent, how many seeds solved.

3. Pick and place (IV.1.3): grasp choice, approach and transfer.
4. The transfer's lift and set-down (IV.1, lama.paths.depart): on each case
   the transfer as planned now -- lifted off its supports, carried clear, set
   down (``plan_carry``) -- and as it was planned before, one leg straight from
   the grasp to the goal (``plan_leg``), both timed in this process; the ratio
   new / old, each in units of the baseline's check of the straight transfer,
   and the travel of both.

Seeded; about two minutes.  ``--lift`` runs section 4 alone.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path as FilePath

import coal
import numpy as np

sys.path.insert(0, str(FilePath(__file__).resolve().parents[1] / "tests" / "paths"))
sys.path.insert(0, str(FilePath(__file__).resolve().parents[1]))

from _paths_helpers import HOLE_CELL, INCH, world_of  # noqa: E402

from lama.cli import example_path  # noqa: E402
from lama.constraints.placement import build_world  # noqa: E402
from lama.geometry.frame import Frame  # noqa: E402
from lama.paths import (  # noqa: E402
    HAND,
    HandPose,
    NoPathFound,
    PathOptions,
    PathScene,
    check_segment,
    plan_path,
    segment_blocker,
    simple_top_grip,
)
from lama.paths.pick import plan_pick_and_place  # noqa: E402
from lama.read import load  # noqa: E402
from tests.grasp._helpers import ROD_INSERTION, example_world  # noqa: E402
from lama.tolerances import OVERLAP_EPS  # noqa: E402

RESOLUTION = 0.001 * INCH

CLUTTER_WITH_PUCK = """
(UNITS INCH)
(INCLUDE "cell.lama")
(OBJECT (TYPE CYL) (RADIUS 0.25) (LENGTH 0.3) (NAME PUCK-BODY))
(PART PUCK PUCK-BODY)
(PLACE PUCK (AT 5.3 5.3 0.15))
"""


class Discretised:
    """The baseline: raw coal at poses every ``RESOLUTION`` along a segment."""

    def __init__(self, scene: PathScene):
        self.manager = coal.DynamicAABBTreeCollisionManager()
        self.keep = []
        for s in scene.obstacles:
            for p in s.pieces:
                obj = coal.CollisionObject(p.geometry, p.transform)
                self.keep.append(obj)
                self.manager.registerObject(obj)
        self.manager.setup()
        self.movers = []
        for m in scene.mover_pieces:
            obj = coal.CollisionObject(m.geometry, coal.Transform3s())
            self.movers.append((obj, m.frame))
        self.radius = scene.radius

    def poses(self, a: HandPose, b: HandPose) -> int:
        n = max(1, math.ceil(a.distance(b) / RESOLUTION), math.ceil(self.radius * abs(b.r - a.r) / RESOLUTION))
        return n + 1

    def collides(self, a: HandPose, b: HandPose) -> bool:
        n = self.poses(a, b) - 1
        for i in range(n + 1):
            s = i / n
            p = a.interpolate(b, s)
            hand = p.frame()
            for obj, local in self.movers:
                f = hand @ local
                obj.setTransform(coal.Transform3s(f.rotation, f.translation))
                obj.computeAABB()
                cb = coal.CollisionCallBackDefault()
                cb.data.request.security_margin = -OVERLAP_EPS
                self.manager.collide(obj, cb)
                if cb.data.result.isCollision():
                    return True
        return False


def timed(fn, repeat: int = 1) -> tuple[float, object]:
    out = fn()
    t0 = time.perf_counter()
    for _ in range(repeat):
        out = fn()
    return (time.perf_counter() - t0) / repeat, out


def segment_rows(name: str, scene: PathScene, segments: list[tuple[str, HandPose, HandPose]]) -> None:
    """Print the segment table of one cell."""
    base = Discretised(scene)
    for label, a, b in segments:
        t_base, hit_base = timed(lambda: base.collides(a, b))
        t_all, chk = timed(lambda: check_segment(scene, a, b, exact_boxes=False), 5)
        t_first, blocker = timed(lambda: segment_blocker(scene, a, b), 5)
        agree = (not chk.clear) == hit_base == (blocker is not None)
        print(f"  {name:8s} {label:28s} {base.poses(a, b):6d} poses  baseline {t_base * 1e3:8.2f} ms  "
              f"check_segment {t_all * 1e3:7.2f} ms (x{t_base / t_all:6.1f})  "
              f"segment_blocker {t_first * 1e3:7.2f} ms (x{t_base / t_first:6.1f})  "
              f"{'blocked' if hit_base else 'clear  '} {'agree' if agree else 'DISAGREE'}")


def main() -> None:
    print("1. straight segments: time per check, and the baseline's over ours (x)")
    # --- piston cell, IV.8 -----------------------------------------------------------------
    pick = plan_pick_and_place(example_world("piston/rod-onto-pin.lama"), ROD_INSERTION)
    piston = pick.transfer_scene
    start, goal = pick.transfer.path.start, pick.transfer.path.goal
    high = goal.moved(z=2.85 * INCH)
    segment_rows("piston", piston, [
        ("straight to the pin (blocked)", start, goal),
        ("descent into the cavity", high, goal),
        ("across, turning 90 deg", start.moved(z=2.85 * INCH), high.moved(r=math.pi / 2)),
    ])
    # --- cluttered cell ----------------------------------------------------------------------
    clutter_world = world_of(CLUTTER_WITH_PUCK, "clutter")
    pgrip = simple_top_grip(clutter_world, "PUCK")
    p0 = pgrip.hand_pose(clutter_world.parts["PUCK"].pose)
    p1 = p0.moved(x=-3.75 * INCH, y=-4.0 * INCH)
    clutter = PathScene.of(clutter_world.attach("PUCK", HAND), p0, pgrip.opening)
    segment_rows("clutter", clutter, [
        ("straight across (blocked)", p0, p1),
        ("across above the blocks", p0.moved(z=3.2 * INCH), p1.moved(z=3.2 * INCH)),
        ("across, turning 90 deg", p0.moved(z=3.2 * INCH), p1.moved(z=3.2 * INCH, r=math.pi / 2)),
    ])

    # --- more cases: the rod over the vise, a freer spot in the clutter, the peg in its bore -----
    model = load(example_path("piston", "cell.lama"))
    cell = build_world(model.cell, dict(model.parts))[0]
    rgrip = simple_top_grip(cell, "ROD")
    rod = cell.parts["ROD"].pose
    r0 = rgrip.hand_pose(rod)
    r1 = rgrip.hand_pose(Frame(rod.rotation, rod.translation + [-8 * INCH, -3 * INCH, 0.0]))
    over_vise = PathScene.of(cell.attach("ROD", HAND), r0, rgrip.opening)
    p2 = p0.moved(x=-1.0 * INCH, y=-1.0 * INCH)
    hole = world_of(HOLE_CELL % "").attach("PEG", HAND)
    h0 = HandPose(0.85 * INCH, 0.0, 0.5 * INCH, math.pi / 2)
    h1 = HandPose(0.85 * INCH, 3.0 * INCH, 0.125 * INCH, math.pi / 2)
    bore = PathScene.of(hole, h0, 0.25 * INCH)
    rise, sample = PathOptions(), PathOptions(rise=False)
    cases = [
        ("piston", "IV.8: rod to the pin", piston, start, goal, rise),
        ("piston", "rod over the vise", over_vise, r0, r1, rise),
        ("piston", "rod over the vise", over_vise, r0, r1, sample),
        ("clutter", "puck to a chimney", clutter, p0, p1, rise),
        ("clutter", "puck to a chimney", clutter, p0, p1, sample),
        ("clutter", "puck to an open spot", clutter, p0, p2, rise),
        ("clutter", "puck to an open spot", clutter, p0, p2, sample),
        ("bore", "peg out of its bore", bore, h0, h1, rise),
    ]
    print("\n2. planning (rise-above; RRT-Connect where rising fails, or alone with rising off):")
    print("   time per plan, median over seeds 0-4, and in units of the baseline's check of the straight segment")
    units: dict[tuple[str, str], float] = {}
    for cell_name, label, scene, a, b, options in cases:
        key = (cell_name, label)
        if key not in units:
            units[key] = timed(lambda: Discretised(scene).collides(a, b))[0]
        times, checks, solved, methods = [], [], 0, set()
        for seed in range(5):
            t0 = time.perf_counter()
            try:
                planned = plan_path(scene, a, b, replace(options, seed=seed))
                queries = planned.queries
                methods.add(planned.method)
                solved += 1
            except NoPathFound as e:
                queries = e.queries
            times.append(time.perf_counter() - t0)
            checks.append(sum(q.motions_checked for q in queries))
        t = float(np.median(times))
        how = "rise-above first" if options.rise else "RRT-Connect alone"
        print(f"  {cell_name:8s} {label:22s} {how:18s} solved {solved}/5 ({', '.join(sorted(methods)) or '-'}); "
              f"{t * 1e3:8.1f} ms (min {min(times) * 1e3:.0f}, max {max(times) * 1e3:.0f}) "
              f"= {t / units[key]:7.2f} baseline checks; motion checks median {int(np.median(checks))} (max {max(checks)})")

    pick_rows()


def pick_rows() -> None:
    """Pick and place (IV.1.3): grasp choice, approach and transfer, each timed, in
    units of the baseline's check of the straight transfer segment."""
    from lama.grasp import Operation, legal_grasps
    from lama.paths.pick import plan_approach, plan_transfer
    from lama.grasp import choose
    from tests.grasp.test_prune import HEMMED
    from tests.paths.test_paths_pick import _crate

    print("\n3. pick and place (IV.1.3): grasp ranges and choice, the approach, the transfer;")
    print("   time of each, and the total in units of the baseline's check of the straight transfer")
    hemmed = world_of(HEMMED)
    away = Frame.from_offset_angles((3.0 * INCH, -1.0 * INCH, 0.4 * INCH), (0.0, 0.0, math.pi / 2))
    along = Operation("BLOCK", (Frame.translation_only((3.0 * INCH, 0.0, 0.4 * INCH)),))
    cases = [("piston", "IV.8: rod onto the pin", example_world("piston/rod-onto-pin.lama"), ROD_INSERTION),
             ("hemmed", "block out of its corner", hemmed, Operation("BLOCK", (away,))),
             ("crate", "past a certain crate", world_of(_crate(0.85, 0.0)), along),
             ("crate", "past an uncertain crate", world_of(_crate(0.85, 0.25)), along)]
    for cell_name, label, world, op in cases:
        t_total, pick = timed(lambda: plan_pick_and_place(world, op), 3)
        t_grasp, choice = timed(lambda: choose(legal_grasps(world, op), world), 3)
        t_app, _ = timed(lambda: plan_approach(world, choice, pick.approach.path.start), 3)
        t_tr, _ = timed(lambda: plan_transfer(world, choice), 3)
        scene = pick.transfer_scene
        unit = timed(lambda: Discretised(scene).collides(pick.transfer.path.start, pick.transfer.path.goal))[0]
        print(f"  {cell_name:8s} {label:24s} {choice.chosen.name:24s} total {t_total * 1e3:7.1f} ms = "
              f"{t_total / unit:5.2f} baseline checks (grasp {t_grasp * 1e3:.1f} ms, approach {t_app * 1e3:.1f} ms "
              f"[{pick.approach.method}], transfer {t_tr * 1e3:.1f} ms [{pick.transfer.method}])")


def lift_rows() -> None:
    """The cost of lifting and setting down: the transfer with its lift and
    set-down against the one-leg transfer it replaced, in the same process."""
    from lama.grasp import Operation, choose, legal_grasps
    from lama.paths.pick import grip_of, plan_carry, plan_leg

    print("\n4. the transfer's lift and set-down (IV.1): time per transfer, with them (new) and the old")
    print("   one-leg transfer from the grasp to the goal (old), the ratio, and each in baseline checks")
    data = FilePath(__file__).resolve().parents[1] / "tests" / "data" / "paths"

    def cell(path):
        model = load(path)
        return build_world(model.cell, dict(model.parts))[0]

    piston_cell = cell(example_path("piston", "cell.lama"))
    rod = piston_cell.parts["ROD"].pose
    cases = [
        ("box", "box across the table", cell(data / "box-on-table.lama"), "BOX",
         Frame.translation_only((4.5 * INCH, 3.0 * INCH, 0.5 * INCH)), False),
        ("platform", "pin off a platform", cell(data / "pin-on-platform.lama"), "PIN",
         Frame.from_offset_angles((3.0 * INCH, 2.0 * INCH, 0.15 * INCH), (0.0, math.pi / 2, 0.0)), False),
        ("corner", "box out of a corner", cell(data / "box-in-corner.lama"), "BOX",
         Frame.translation_only((-2.0 * INCH, 2.0 * INCH, 0.3 * INCH)), False),
        ("piston", "pin across the table", piston_cell, "PISTON-PIN",
         Frame.from_offset_angles((3.0 * INCH, 3.0 * INCH, 0.0805 * INCH), (0.0, math.pi / 2, 0.0)), False),
        ("piston", "rod over the vise", piston_cell, "ROD",
         Frame(rod.rotation, rod.translation + [-8 * INCH, -3 * INCH, 0.0]), False),
        ("vise", "block out of the vise", cell(data / "clamped.lama"), "BLOCK",
         Frame.translation_only((4.5 * INCH, 3.0 * INCH, 0.5 * INCH)), True),
    ]
    ratios = []
    for cell_name, label, world, part, goal_pose, open_vise in cases:
        op = Operation(part, (goal_pose,))
        choice = choose(legal_grasps(world, op), world)
        grip = grip_of(choice)
        grasp = HandPose.of(choice.initial_hand_frame)
        goal = grip.goal_pose(goal_pose)
        before = opened_vise_world(world) if open_vise else world
        held = before.attach(part, HAND)
        t_new, new = timed(lambda: plan_carry(world, part, grip, goal_pose, start=grasp, open_vise=open_vise), 3)
        t_old, old = timed(lambda: plan_leg(held, grasp, goal, grip.opening), 3)
        unit = timed(lambda: Discretised(new.scene).collides(grasp, goal))[0]
        ratios.append(t_new / t_old)
        print(f"  {cell_name:8s} {label:22s} new {t_new * 1e3:7.1f} ms ({t_new / unit:5.2f} baseline checks, "
              f"{len(new.planned.path)} waypoints, {new.planned.path.length() / INCH:.3g} in)  "
              f"old {t_old * 1e3:7.1f} ms ({t_old / unit:5.2f}, {len(old.planned.path)} waypoints, "
              f"{old.planned.path.length() / INCH:.3g} in)  new/old x{t_new / t_old:5.2f}")
    print(f"  new/old: median x{float(np.median(ratios)):.2f}, min x{min(ratios):.2f}, max x{max(ratios):.2f}")


def opened_vise_world(world):
    from lama.paths.pick import opened_vise

    return opened_vise(world)


if __name__ == "__main__":
    if "--lift" in sys.argv[1:]:
        lift_rows()
    else:
        main()
        lift_rows()
