"""Where the cell's parts may really be: their declared uncertainty as ranges and
as interaction volumes (thesis IV.2, III.3.1, V.2.1).

"The volumes used for detecting contacts are not simply the volume of the
parts involved but the interaction volume ... the union of the volume of the
part at all the positions and orientations it might have.  Thus, an
intersection between two interaction volumes means that a contact might
occur" (IV.2).  A PLACE's (UNCERTAINTY (POSITION p) (ANGLE a) (TILT t))
reaches the world as :class:`lama.spatial.world.Uncertainty`;
:func:`pose_uncertainty` says how a part's pose is uncertain exactly as
:meth:`lama.spatial.world.World.sampled` draws it, and :func:`interaction_solid`
gives its interaction volume (:func:`lama.spatial.interaction.interaction_volume`)
as a :class:`~lama.spatial.intersection.Solid` whose pieces keep their
primitives' names, for grasp pruning and path planning alike.
"""

from __future__ import annotations

from dataclasses import dataclass

from lama.geometry.frame import Frame
from lama.spatial.interaction import Uncertainty as PoseRanges
from lama.spatial.interaction import interaction_volume
from lama.spatial.intersection import Solid
from lama.spatial.world import Uncertainty, World


#: The fixture that clamps parts; the physical backend moves it with what it clamps.
VISE = "VISE"


@dataclass(frozen=True)
class PoseUncertainty:
    """Where a part may really be (LANGUAGE.md 4): ``uncertainty`` (the world's
    scalar POSITION, ANGLE, TILT) declared on ``source`` -- the part itself, or
    the part at the root of its holders, which it follows -- about ``centre``,
    that part's origin in the world.

    ``vertical``: the displacement runs along z too and TILT applies -- a part
    clamped in the vise, which the physical backend moves (with the vise) by
    its declared uncertainty along every axis (:mod:`lama.sim.physics`); a part
    resting on something keeps its support (:meth:`World.sampled`).
    """

    source: str
    uncertainty: Uncertainty
    centre: tuple[float, float, float]
    vertical: bool = False

    def ranges(self) -> PoseRanges:
        """The same ranges as :mod:`lama.spatial.interaction` takes them, about a
        frame with the world's axes at ``centre``: +-POSITION along x and y (and
        z when ``vertical``), +-TILT about x and y, +-ANGLE about z
        (``World.sampled``'s ``Rz Ry Rx``)."""
        u = self.uncertainty
        z = u.position if self.vertical else 0.0
        return PoseRanges(position=(u.position, u.position, z), angles=(u.tilt, u.tilt, u.angle))

    def frame(self) -> Frame:
        return Frame.translation_only(self.centre)


def _declared(placed) -> bool:
    u = placed.uncertainty
    return u.position > 0.0 or u.angle > 0.0 or u.tilt > 0.0


def pose_uncertainty(world: World, name: str) -> PoseUncertainty | None:
    """How uncertain the pose of ``name`` is, as the cell's samples draw it; None
    when it is certain.

    A part resting on something moves as :meth:`World.sampled` draws it; a part
    attached to another part follows the part at the root of its holders; a part
    clamped in the vise moves, with the vise, by its own declared uncertainty
    along every axis (``vertical``), and so does the VISE itself (by the first
    clamped part's, in name order, as :mod:`lama.sim.physics` draws it).  The
    hand's load is certain (the hand's positioning error is its accuracy), and
    so are the other fixtures and parts declared without uncertainty.
    """
    if name == VISE and name not in world.parts:
        for n in sorted(world.parts):
            placed = world.parts[n]
            if placed.holder == VISE and _declared(placed):
                return PoseUncertainty(n, placed.uncertainty, tuple(float(v) for v in placed.pose.translation), True)
        return None
    if name not in world.parts:
        return None
    root = name
    while world.parts[root].holder is not None and world.parts[root].holder != VISE:
        holder = world.parts[root].holder
        if holder not in world.parts:
            return None
        root = holder
    placed = world.parts[root]
    if not _declared(placed):
        return None
    return PoseUncertainty(root, placed.uncertainty, tuple(float(v) for v in placed.pose.translation),
                           placed.holder == VISE)


def interaction_solid(world: World, name: str) -> Solid:
    """``name``'s solid over every pose its declared uncertainty allows: its
    interaction volume (thesis IV.2, III.3.1; :func:`lama.spatial.interaction.interaction_volume`),
    each piece labelled with its primitive's name.  The nominal solid when its
    pose is certain.

    Each piece of the nominal solid (its outer polygon for a true cylinder, which
    contains it) is rotated over the angle ranges about the centre and swept
    over the positions: conservative, and exact for positions alone.
    """
    placed = world.placed(name)
    nominal = Solid.from_part(placed.part, placed.pose, name=name)
    pu = pose_uncertainty(world, name)
    if pu is None:
        return nominal
    ranges, frame = pu.ranges(), pu.frame()
    pieces = [(pc.label, q) for pc in nominal.pieces for q in interaction_volume([pc.outer], ranges, frame)]
    return Solid.from_polyhedra(name, pieces)


__all__ = ["VISE", "PoseUncertainty", "interaction_solid", "pose_uncertainty"]
