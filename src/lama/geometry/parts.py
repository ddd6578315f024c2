"""Part trees: primitives linked into parts, and feature paths (thesis II.2.2, II.3).

A :class:`Part` is an immutable value: its objects (each a primitive at a frame
in the part's frame), the direct members it was written with, its nested parts
and its aliases.  The part's frame is its root object's frame (LANGUAGE.md 3).

The solid a part occupies is ``union(positive primitives) - union(negative
primitives)``: a hole cuts every positive member it crosses, whatever the order
the members were written in.

Feature paths ``[PART MEMBER FEATURE]`` are resolved by :func:`resolve`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.convex import ConvexPolyhedron, csg_volume
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cylinder, Feature, Primitive
from lama.tolerances import CLIP_EPS

#: Materials and their densities, kg/m^3 (LANGUAGE.md 3).
MATERIAL_DENSITY = {"STEEL": 7850.0, "ALUMINIUM": 2700.0, "ALUMINUM": 2700.0, "BRASS": 8500.0, "PLASTIC": 1200.0}
#: Density of a part that names none: steel, like the thesis's engine parts.
DEFAULT_DENSITY = MATERIAL_DENSITY["STEEL"]


@dataclass(frozen=True)
class PartObject:
    """One primitive of a part, at ``frame`` in the part's frame.

    ``parent`` is the object it is LINKed to (None for the part's root) and
    ``link`` its frame in the parent's frame.
    """

    name: str
    primitive: Primitive
    frame: Frame
    parent: str | None
    link: Frame

    @property
    def negative(self) -> bool:
        return self.primitive.negative

    def polyhedron(self) -> ConvexPolyhedron:
        """The polyhedral model in the part's frame."""
        return self.primitive.polyhedron.transformed(self.frame)

    def feature(self, name: str) -> Feature | None:
        """A feature of this object, in the part's frame (None if it has none)."""
        local = self.primitive.feature(name)
        return None if local is None else local.transformed(self.frame)


def _frozen_map(d: Mapping | None) -> Mapping:
    return MappingProxyType(dict(d or {}))


@dataclass(frozen=True)
class Part:
    """A rigid part: its objects, members, nested parts and aliases."""

    name: str
    objects: tuple[PartObject, ...]
    root: str
    members: tuple[str, ...]
    subparts: Mapping[str, "Part"] = field(default_factory=dict)
    aliases: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    density: float = DEFAULT_DENSITY
    material: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "subparts", _frozen_map(self.subparts))
        object.__setattr__(self, "aliases", _frozen_map(self.aliases))

    # --- lookup ---------------------------------------------------------------
    def object(self, name: str) -> PartObject:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def object_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def all_subparts(self) -> dict[str, "Part"]:
        """Every nested part, at any depth, by name."""
        out: dict[str, Part] = {}
        for name, sub in self.subparts.items():
            out[name] = sub
            out.update(sub.all_subparts())
        return out

    def subpart_frame(self, name: str) -> Frame:
        """A nested part's frame in this part's frame (its root object's frame)."""
        sub = self.all_subparts()[name]
        return self.object(sub.root).frame

    @property
    def root_object(self) -> PartObject:
        return self.object(self.root)

    def with_alias(self, alias: str, target: tuple[str, ...]) -> "Part":
        aliases = dict(self.aliases)
        aliases[alias] = target
        return Part(self.name, self.objects, self.root, self.members, self.subparts, aliases, self.density, self.material)

    # --- solids -----------------------------------------------------------------
    def positives(self) -> list[ConvexPolyhedron]:
        return [o.polyhedron() for o in self.objects if not o.negative]

    def negatives(self) -> list[ConvexPolyhedron]:
        return [o.polyhedron() for o in self.objects if o.negative]

    def polyhedral_volume(self) -> float:
        """Volume of the polyhedral model, exactly, by inclusion-exclusion."""
        return csg_volume(self.positives(), self.negatives())

    def true_volume_exact(self) -> float | None:
        """Volume with every cylinder a true cylinder, when it is analytic.

        It is when positives are pairwise disjoint and each negative lies inside
        one positive and meets no other negative: then it is the signed sum of
        the primitives' volumes.  Otherwise None (see
        :func:`lama.geometry.mesh.true_volume`, which estimates it).
        """
        if not self._simple_csg():
            return None
        return sum(-o.primitive.true_volume() if o.negative else o.primitive.true_volume() for o in self.objects)

    def _simple_csg(self) -> bool:
        """True when the true solids' volumes simply add up: positives pairwise
        disjoint and each negative inside one positive, meeting no other
        negative and no other positive.

        Decided on outer and inner polyhedral bounds of the true solids (a
        cylinder's circumscribed n-gon contains it, its inscribed n-gon lies in
        it), so the answer is never wrong, only sometimes "not simple".
        """
        outer = [(o, _outer(o)) for o in self.objects]
        pos = [(o, s) for o, s in outer if not o.negative]
        neg = [(o, s) for o, s in outer if o.negative]
        for group in (pos, neg):
            for i in range(len(group)):
                for j in range(i + 1, len(group)):
                    if not group[i][1].intersect(group[j][1]).is_empty:
                        return False
        for _, hole in neg:
            hosts = [(o, p) for o, p in pos if not p.intersect(hole).is_empty]
            if len(hosts) != 1:
                return False
            host_inner = hosts[0][0].polyhedron()
            if not np.all(host_inner.contains(hole.vertices, tol=CLIP_EPS)):
                return False
        return True

    def bounds(self, pose: Frame | None = None) -> np.ndarray:
        """Axis-aligned bounds ``[[min xyz], [max xyz]]`` of the positive
        primitives' true solids, in the part's frame or, given ``pose``, in the
        frame the part is placed in."""
        pose = Frame.identity() if pose is None else pose
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for o in self.objects:
            if o.negative:
                continue
            frame = pose @ o.frame
            prim = o.primitive
            if isinstance(prim, Cylinder):
                # Exact for a true cylinder: its end discs' extents.
                axis = frame.axis(2)
                ext = prim.radius * np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0))
                ends = frame.apply(np.array([[0.0, 0.0, -prim.length / 2], [0.0, 0.0, prim.length / 2]]))
                pts = np.vstack([ends - ext, ends + ext])
            else:
                pts = frame.apply(prim.polyhedron.vertices)
            lo = np.minimum(lo, pts.min(axis=0))
            hi = np.maximum(hi, pts.max(axis=0))
        return np.vstack([lo, hi])


def _outer(o: PartObject) -> ConvexPolyhedron:
    """A polyhedron containing the object's true solid (in the part's frame)."""
    prim = o.primitive
    if isinstance(prim, Cylinder) and not prim.negative:
        circumscribed = Cylinder(prim.radius, prim.length, prim.sides, negative=True)
        return circumscribed.polyhedron.transformed(o.frame)
    return o.polyhedron()


@dataclass(frozen=True)
class Resolved:
    """What a feature path names, with frames in the part's frame.

    ``obj`` is the object named (None for the whole part or a nested part),
    ``subpart`` the nested part named, ``feature`` the feature (None for a
    whole object or part) and ``frame`` the frame of the most specific of these.
    """

    part: Part
    path: tuple[str, ...]
    obj: PartObject | None
    subpart: Part | None
    feature: Feature | None
    frame: Frame

    @property
    def primitive(self) -> Primitive | None:
        return None if self.obj is None else self.obj.primitive

    def in_world(self, part_pose: Frame) -> Frame:
        """The frame in the world, for the part placed at ``part_pose``."""
        return part_pose @ self.frame

    def world_feature(self, part_pose: Frame) -> Feature | None:
        return None if self.feature is None else self.feature.transformed(part_pose)


def _names_hint(kind: str, names) -> str:
    names = sorted(set(names))
    return f"{kind}: {', '.join(names)}" if names else f"{kind}: none"


def resolve(part: Part, names: tuple[str, ...]) -> Resolved:
    """Resolve the names after the part's in a feature path ``[PART name...]``.

    Each name is, in turn, an alias of the part (or nested part) named so far,
    one of its objects or nested parts (at any depth: object names are unique
    within a part tree), or a feature (a face name, SIDE, CENTER) of the thing
    named so far; a (nested) part's features are its root object's.  An alias
    stands for its target path, read relative to the part that defines it.  A
    name that is none of these raises :class:`LamaModelError` listing what is
    available.
    """
    path: list[str] = [part.name]
    obj: PartObject | None = None
    sub: Part | None = None
    feature: Feature | None = None
    frame = Frame.identity()
    container = part
    subparts = part.all_subparts()
    rest = list(names)
    expansions = 0
    while rest:
        name = rest.pop(0)
        if feature is not None:
            raise LamaModelError(
                f"expected the path to end after the feature {feature.name}, found {name}"
            )
        if obj is None and name in container.aliases:
            expansions += 1
            if expansions > 32:
                raise LamaModelError(f"the aliases of {container.name} refer to each other in a cycle")
            rest = list(container.aliases[name]) + rest
            continue
        if obj is None and name in container.object_names():
            obj = part.object(name)
            frame = obj.frame
            path.append(name)
            continue
        if obj is None and name in container.all_subparts():
            sub = subparts[name]
            container = sub
            frame = part.subpart_frame(name)
            path.append(name)
            continue
        holder = obj if obj is not None else part.object(container.root)
        feat = holder.feature(name)
        if feat is not None:
            feature = feat
            frame = feat.frame
            path.append(name)
            continue
        what = obj.name if obj is not None else container.name
        avail = []
        if obj is None:
            avail.append(_names_hint("members", list(container.object_names()) + list(container.all_subparts())))
            if container.aliases:
                avail.append(_names_hint("aliases", container.aliases))
        avail.append(_names_hint("features", holder.primitive.feature_names()))
        raise LamaModelError(
            f"expected a member or feature of {what} after [{' '.join(path)}], found {name}; "
            + "; ".join(avail)
        )
    return Resolved(part, tuple(path), obj, sub, feature, frame)
