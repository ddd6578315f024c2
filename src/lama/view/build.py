"""``lama view``: a cell, a plan or a parts file (with a run's trace and its
program) as one self-contained page (lama.view.scene, lama.view.page)."""

from __future__ import annotations

from pathlib import Path

from lama.geometry.frame import Frame
from lama.view.page import page_html
from lama.view.scene import cell_scene, grasp_value, parts_scene, path_value


def view_scene(model, world, title: str, *, trace=None, program_path: str | None = None,
               grasps: tuple[str, ...] = (), paths: tuple[tuple[str, Frame], ...] = ()) -> dict:
    """The scene of a read model (with its world when it has a cell): its solids,
    the chosen grasps of ``grasps``, the planned paths of ``paths`` ((part, goal
    pose) pairs), a read ``trace`` (lama.view.trace.Trace) and the program's text."""
    if world is None:
        scene = parts_scene(model, title)
    else:
        scene = cell_scene(model, world, title)
        scene["grasps"] = [grasp_value(world, name) for name in grasps]
        scene["paths"] = [path_value(world, name, goal) for name, goal in paths]
    if trace is not None:
        scene["trace"] = trace.to_scene()
    if program_path is not None:
        scene["program"] = {"name": str(program_path), "text": Path(program_path).read_text(encoding="utf-8")}
    return scene


def view_page(scene: dict) -> str:
    return page_html(scene)


__all__ = ["view_page", "view_scene"]
