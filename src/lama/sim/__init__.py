"""Backends that run LLAMA's motions (DESIGN.md 10).

- :mod:`lama.sim.protocol`: the manipulator interface (plain values and one
  Protocol); the interpreter depends on nothing else of this package.
- :mod:`lama.sim.kinematic`: exact geometry, no dynamics, over a
  :class:`lama.spatial.world.World`.

Nothing is imported here, so reading the protocol does not load the geometry.
"""
