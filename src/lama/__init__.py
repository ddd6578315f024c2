"""LAMA: a Python rebuild of Lozano-Perez's Mechanical Assembly System (MIT, 1976).

The package is layered (see ``docs/design.md``): ``lama.errors`` and
``lama.tolerances`` at the bottom, then ``lama.geometry`` (frames, primitives,
parts, meshes, convex decomposition), then ``lama.read`` (the ``.lama`` reader,
which builds the model), and ``lama.cli`` on top.  A lower layer never imports a
higher one.
"""

__version__ = "0.1.0"
