"""The backends LLAMA runs on, by name: one table, one constructor shape.

Every backend is a :class:`lama.sim.protocol.ManipulatorBackend` built the same
way, ``Backend(start, options=None)``: ``start`` is the
:class:`lama.sim.start.StartState` a trial drew (:func:`lama.sim.start.draw_start`,
the one sampler of the cell's declared uncertainty), ``options`` the backend's
own frozen options value (None: its defaults).  Adding a backend (a 6-DOF arm,
later) is one new module with such a class and one line in :data:`BACKENDS`.

Backends are imported when first built, so a kinematic run never loads MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module
from types import MappingProxyType
from typing import Mapping

from lama.errors import LamaUserError
from lama.sim.protocol import ManipulatorBackend
from lama.sim.start import Sampling, StartState, draw_start
from lama.spatial.world import World


@dataclass(frozen=True)
class BackendEntry:
    """One backend: its class and its options' class (``module:Name``) and one
    line saying what it is."""

    backend: str
    options: str
    summary: str

    def load(self, which: str) -> type:
        module, _, name = getattr(self, which).partition(":")
        return getattr(import_module(module), name)


#: Every backend, by the name ``lama run --backend`` takes.
BACKENDS: Mapping[str, BackendEntry] = MappingProxyType({
    "kinematic": BackendEntry("lama.sim.kinematic:KinematicBackend", "lama.sim.kinematic:KinematicOptions",
                              "exact geometry, rigid stops and quasi-static forces"),
    "physics": BackendEntry("lama.sim.physics:PhysicsBackend", "lama.sim.physics:PhysicsOptions",
                            "MuJoCo: contact dynamics, friction grasps, a 1 kHz force controller"),
})


def backend_names() -> tuple[str, ...]:
    """The registered backends' names."""
    return tuple(BACKENDS)


def _entry(name: str) -> BackendEntry:
    if name not in BACKENDS:
        raise LamaUserError(f"expected a backend ({', '.join(BACKENDS)}), found {name}")
    return BACKENDS[name]


def build_backend(name: str, start: StartState, options=None) -> ManipulatorBackend:
    """Backend ``name`` at ``start`` (``options``: its options value, None: its defaults)."""
    entry = _entry(name)
    cls = entry.load("backend")
    if options is not None and not isinstance(options, entry.load("options")):
        raise TypeError(f"expected {entry.options} for the {name} backend, found {type(options).__name__}")
    return cls(start, options)


def backend_at(name: str, world: World, seed: int = 0, start: Mapping[str, float] | None = None, options=None,
               sampling: Sampling = Sampling()) -> ManipulatorBackend:
    """Backend ``name`` on ``world`` from ``seed``: :func:`lama.sim.start.draw_start`
    (``start``: the commanded axes, default the cell's MANIPULATOR START;
    ``sampling``: which declared errors are drawn), then :func:`build_backend`."""
    return build_backend(name, draw_start(world, seed, sampling, start), options)


__all__ = ["BACKENDS", "BackendEntry", "backend_at", "backend_names", "build_backend"]
