"""Inoue's peg-in-hole insertion on the physical backend: a seeded campaign.

Thesis V.1.1 (fig. 5.2, Inoue's program) and fig. 1.10 (the strategy as LAMA
holds it): DROP-INTO (tilt about R, shift in Y, land in X), MATE (find the
hole's edges in Z, centre, make contact in Y, rotate back with Z and Y
complying), PUSH-INTO (push in X with Y, Z and R complying).  What mattered on
MuJoCo (../shared/PHYSICS.md): a tilt of about 0.1 rad, a Y shift of at least
the largest lateral error, R complying during PUSH-INTO, and backing off in X
when the rim hooks on the mouth and blocks both Z probes.

:func:`inoue_insertion` is a plain function of a backend and the program's
knowledge (:class:`InoueGeometry`, from the nominal cell only), issuing
:class:`lama.sim.protocol.MotionCommand` s as the LLAMA interpreter will, so it
mirrors one to one into a LLAMA program.  :func:`position_only_insertion` is the
baseline: straight in by position.

Each of ``--seeds`` seeded samples of the declared uncertainty (the block's
UNCERTAINTY, the manipulator's ACCURACY, the sensor's bias and noise) runs both
programs; a trial assembles when the pin is fully in the hole (lama's FITS-IN on
the final World, within :data:`FITS_LENGTH_TOL` and :data:`FITS_ANGLE_TOL`) and
the geometric penetration of pin and block stayed below
:data:`PENETRATION_LIMIT` times the clearance.

    python benchmarks/campaign_inoue.py --seeds 20 --workers 2
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lama.constraints.evaluate import evaluate
from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.geometry.frame import rot_z
from lama.read import load
from lama.sim.physics import PhysicsBackend, PhysicsOptions, inoue_start
from lama.sim.protocol import AxisMotion, ForceTest, MotionCommand, Termination
from lama.spatial.world import INCH, World

CELL = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples" / "inoue" / "cell.lama"

# --- the strategy's parameters (PHYSICS.md: what mattered, what did not) ---------------------

#: DROP-INTO's tilt about R, radians (0.1 or more; 0.05 gave 13/20).
TILT = 0.1
#: DROP-INTO's shift puts the pin's leading corner inside the hole's rim by this
#: many times the largest lateral error (2x worked; 0.5x gave 7/20).
SHIFT_FACTOR = 2.0
#: Forces, newtons: landing, probing the edges, the sideways contact of MATE,
#: inserting (0.5-3 N made little difference).
LANDING_FORCE = 1.0
PROBE_FORCE = 0.5
CONTACT_FORCE = 0.3
INSERT_FORCE = 3.0
#: The emergency stop: above the grip's and the vise's squeeze (15 N, 20 N).
EMERGENCY_STOP = 30.0
#: When both Z probes stop within this of where they started, the rim has hooked
#: on the mouth: back off in X by HOOK_BACKOFF and probe again, at most
#: HOOK_RETRIES times (PHYSICS.md: ~40 um fixed every case).
HOOK_SPAN = 0.002 * INCH
HOOK_BACKOFF = 40e-6
HOOK_RETRIES = 3

#: Success: the geometric penetration of pin and block below this fraction of
#: the radial clearance all along (PHYSICS.md: a soft-contact false pass sinks
#: the pin 70-120 um into the walls).
PENETRATION_LIMIT = 0.2
#: ... and FITS-IN on the final state within FITS_LENGTH_TOL (metres: the pin's
#: tip within one RESOLUTION step, 0.001 in, of the hole's bottom, which no
#: encoder reading could tell apart) and the angle a pin fully in the hole can
#: lean, 2 (clearance + the penetration allowed) / depth.
FITS_LENGTH_TOL = 0.001 * INCH


@dataclass(frozen=True)
class InoueGeometry:
    """What the program knows, from the nominal cell only (thesis V.1.2: the
    strategy's parameters come from the world model): the hole's axis (y, z),
    its mouth's x, its radius and depth; the pin's radius; the pin's tip in the
    hand's frame; the largest lateral error of pin against hole."""

    hole_y: float
    hole_z: float
    mouth_x: float
    hole_radius: float
    hole_depth: float
    pin_radius: float
    tip_in_hand: tuple[float, float, float]
    lateral_error: float

    @classmethod
    def of(cls, world: World, start: dict[str, float]) -> "InoueGeometry":
        hole_r, hole_pose = world.resolve(("BLOCK", "HOLE"))
        hole = hole_r.obj.primitive
        hf = hole_r.in_world(hole_pose)
        axis = hf.axis(2)
        mouth = hf.translation - axis * hole.length / 2.0 * np.sign(axis[0])
        pin_r, pin_pose = world.resolve(("PIN", "PIN-BODY"))
        pin = pin_r.obj.primitive
        pf = pin_r.in_world(pin_pose)
        tip = pf.apply(np.array([0.0, 0.0, pin.length / 2.0]))
        hand = np.array([start["X"], start["Y"], start["Z"]])
        tip_in_hand = rot_z(start["R"]).T @ (tip - hand)
        unc = world.parts["BLOCK"].uncertainty
        error = world.manipulator.accuracy + unc.position + unc.angle * hole.length
        return cls(float(hf.translation[1]), float(hf.translation[2]), float(mouth[0]), hole.radius, hole.length,
                   pin.radius, tuple(float(v) for v in tip_in_hand), float(error))

    def tip(self, hand_xyz: np.ndarray, r: float) -> np.ndarray:
        """Where the program believes the pin's tip is with the hand at ``hand_xyz``, R = r."""
        return hand_xyz + rot_z(r) @ np.array(self.tip_in_hand)


@dataclass
class Outcome:
    """How one program ran: each step's termination, an error if it stopped."""

    steps: list = field(default_factory=list)
    error: str | None = None

    def log(self, step: str, res) -> None:
        self.steps.append((step, res.termination.value, round(res.duration, 4)))


def _one(axis, by, guard=None, push=None, comply=None):
    return MotionCommand((AxisMotion(axis, by, guard=guard, push=push),), emergency_stop=EMERGENCY_STOP,
                         comply=comply or {})


def _hand(b) -> np.ndarray:
    return np.array([b.position("X"), b.position("Y"), b.position("Z")])


def inoue_insertion(b, g: InoueGeometry, tilt: float = TILT) -> Outcome:
    """Inoue's insertion (thesis fig. 5.2 / fig. 1.10) on backend ``b``."""
    out = Outcome()
    r0 = b.position("R")
    # --- DROP-INTO: ROTATE, SHIFT, LANDING ---------------------------------------------------
    res = b.execute(_one("R", tilt))
    out.log("DROP-INTO ROTATE", res)
    r1 = r0 + tilt
    u = np.array([math.cos(tilt), math.sin(tilt)])  # the pin's axis in the table's x-y
    lead = g.tip(_hand(b), r1)[:2] + g.pin_radius * np.array([u[1], -u[0]])  # its leading corner
    want = g.hole_y - g.hole_radius + SHIFT_FACTOR * g.lateral_error
    res = b.execute(_one("Y", want - lead[1]))
    out.log("DROP-INTO SHIFT", res)
    lead = g.tip(_hand(b), r1)[:2] + g.pin_radius * np.array([u[1], -u[0]])
    reach = g.mouth_x - lead[0] + 2.0 * g.lateral_error + 2.0 * g.pin_radius * math.sin(tilt)
    res = b.execute(_one("X", reach, guard=ForceTest("XFORCE", "<", LANDING_FORCE)))
    out.log("DROP-INTO LANDING", res)
    if res.termination is Termination.POSITION:
        out.error = "DROP-INTO: the pin did not land"
        return out
    # --- MATE: EDGE+, EDGE-, CENTER, CONTACT, MATE ----------------------------------------------
    span = 2.0 * (g.hole_radius + g.lateral_error)
    for attempt in range(HOOK_RETRIES + 1):
        z0 = b.position("Z")
        res = b.execute(_one("Z", span, guard=ForceTest("ZFORCE", "<", PROBE_FORCE)))
        out.log("MATE EDGE+", res)
        z1 = b.position("Z")
        res = b.execute(_one("Z", -2.0 * span, guard=ForceTest("ZFORCE", "<", PROBE_FORCE)))
        out.log("MATE EDGE-", res)
        z2 = b.position("Z")
        if abs(z1 - z0) + abs(z2 - z0) > HOOK_SPAN or attempt == HOOK_RETRIES:
            break
        res = b.execute(_one("X", -HOOK_BACKOFF))
        out.log("MATE BACK-OFF", res)
    res = b.execute(_one("Z", (z1 + z2) / 2.0 - b.position("Z")))
    out.log("MATE CENTER", res)
    side = -1.0 if tilt > 0 else 1.0  # toward the leading corner
    res = b.execute(_one("Y", side * span, guard=ForceTest("YFORCE", "<", CONTACT_FORCE)))
    out.log("MATE CONTACT", res)
    # The hand turns about its origin, 0.5 in behind the tip, so turning back
    # draws the leading corner out of the hole unless X presses in as well.
    res = b.execute(_one("R", r0 - b.position("R"), comply={"X": CONTACT_FORCE, "Z": 0.0, "Y": side * CONTACT_FORCE}))
    out.log("MATE MATE", res)
    # --- PUSH-INTO ------------------------------------------------------------------------------------
    res = b.execute(_one("X", g.hole_depth + 2.0 * g.lateral_error, push=INSERT_FORCE,
                         comply={"Y": 0.0, "Z": 0.0, "R": 0.0}))
    out.log("PUSH-INTO PUSH", res)
    if res.termination is not Termination.FORCE:
        out.error = f"PUSH-INTO: ended by {res.termination.value}, not at the bottom"
    return out


def position_only_insertion(b, g: InoueGeometry) -> Outcome:
    """The baseline: straight in by position, pushing to the insertion force."""
    out = Outcome()
    tip = g.tip(_hand(b), b.position("R"))
    res = b.execute(_one("X", g.mouth_x - tip[0] + g.hole_depth + 2.0 * g.lateral_error, push=INSERT_FORCE))
    out.log("INSERT", res)
    return out


# --- the campaign -----------------------------------------------------------------------------------


def nominal() -> tuple[World, dict[str, float]]:
    model = load(CELL)
    world, _ = build_world(model.cell, dict(model.parts))
    return inoue_start(world)


FITS = Relation("FITS-IN", (Ref(("PIN", "PIN-BODY")), Ref(("BLOCK", "HOLE"))))


def trial(args) -> dict:
    """One seeded sample, one program: the outcome and whether it assembled."""
    seed, program, grasp = args
    world, start = nominal()
    g = InoueGeometry.of(world, start)
    t0 = time.perf_counter()
    b = PhysicsBackend(world, seed=seed, start=start, options=PhysicsOptions(grasp=grasp))
    run = inoue_insertion if program == "inoue" else position_only_insertion
    out = run(b, g)
    wall = time.perf_counter() - t0
    clearance = g.hole_radius - g.pin_radius
    lean = 2.0 * (1.0 + PENETRATION_LIMIT) * clearance / g.hole_depth
    verdict = evaluate(FITS, b.world, length_tol=FITS_LENGTH_TOL, angle_tol=lean)
    pen = b.penetration.between("PIN", "BLOCK")
    return {
        "seed": seed, "program": program, "grasp": grasp,
        "assembled": bool(verdict.holds and pen < PENETRATION_LIMIT * clearance),
        "fits": verdict.holds, "detail": verdict.detail, "penetration_um": pen * 1e6,
        "error": out.error, "steps": out.steps, "simulated_s": b.time, "wall_s": wall,
        "errors": {"hand_um": [e * 1e6 for e in b.errors.hand],
                   "block_um": [float(v) * 1e6 for v in b.errors.parts["BLOCK"].apply(world.parts["BLOCK"].pose.translation)
                                - world.parts["BLOCK"].pose.translation]},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--grasp", default="friction", choices=("friction", "weld", "rigid"))
    ap.add_argument("--programs", default="inoue,position")
    ap.add_argument("--json", default=None, help="write every trial here")
    args = ap.parse_args(argv)
    programs = args.programs.split(",")
    jobs = [(s, p, args.grasp) for s in range(args.first_seed, args.first_seed + args.seeds) for p in programs]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(trial, jobs))
    wall = time.perf_counter() - t0
    out = sys.stdout
    for p in programs:
        rows = [r for r in results if r["program"] == p]
        ok = sum(r["assembled"] for r in rows)
        pens = [r["penetration_um"] for r in rows]
        out.write(f"{p:9s} grasp={args.grasp}: {ok}/{len(rows)} assembled; penetration pin-block max {max(pens):.2f} um, "
                  f"median {float(np.median(pens)):.2f} um; simulated {sum(r['simulated_s'] for r in rows):.1f} s, "
                  f"wall {sum(r['wall_s'] for r in rows):.1f} s\n")
        for r in rows:
            if not r["assembled"]:
                out.write(f"  seed {r['seed']}: {r['error'] or r['detail']} (penetration {r['penetration_um']:.2f} um)\n")
    out.write(f"campaign wall time {wall:.1f} s on {args.workers} workers\n")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
