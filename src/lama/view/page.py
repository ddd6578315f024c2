"""One self-contained HTML page of a scene (lama.view.scene): three.js
(vendored from its npm package, lama/view/vendor, MIT licence), the page's
script (lama/view/page.js) and the scene's JSON are all inside the page, so it
works offline from ``file://``.

The browser gets three ES modules it may not fetch: each is kept as text in
the page, turned into a ``blob:`` URL, and the import specifiers between them
are rewritten to those URLs before the page's own module is imported.
"""

from __future__ import annotations

import html
import json
import re
from importlib import resources

#: The vendored three.js files (lama/view/vendor) the page inlines.
THREE_FILES = ("three.core.js", "three.module.js", "OrbitControls.js")
THREE_VERSION = "0.187.0"


def _vendor(name: str) -> str:
    return resources.files("lama.view").joinpath("vendor", name).read_text(encoding="utf-8")


def _json_text(value) -> str:
    """JSON safe inside a <script> element (no closing tag can end it early)."""
    return json.dumps(value, separators=(",", ":")).replace("</", "<\\/")


def _script_text(text: str) -> str:
    """A script's text as it may stand inside a <script> element."""
    if re.search(r"</script|<!--", text, re.IGNORECASE):
        from lama.errors import LamaInternalError

        raise LamaInternalError("a script of the page holds a closing script tag; it cannot be inlined")
    return text


_LOADER = """
(function () {
  const text = (id) => document.getElementById(id).textContent;
  const url = (src) => URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
  const core = url(text('lama-three-core'));
  const three = url(text('lama-three').split("'./three.core.js'").join(JSON.stringify(core)));
  const orbit = url(text('lama-orbit').split("from 'three'").join('from ' + JSON.stringify(three)));
  const app = url(text('lama-app').split("from 'three/orbit'").join('from ' + JSON.stringify(orbit))
                                  .split("from 'three'").join('from ' + JSON.stringify(three)));
  import(app).catch(function (e) {
    document.body.dataset.lamaError = String(e && e.stack || e);
    console.error('lama view: the page could not start: ' + (e && e.stack || e));
  });
})();
"""

_STYLE = """
html, body { margin: 0; height: 100%; overflow: hidden; background: BACKGROUND; color: #e6e9ee;
             font: 13px/1.35 system-ui, sans-serif; }
#lama-canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; }
#lama-panel { position: absolute; top: 8px; left: 8px; max-width: 40%; background: rgba(20,24,32,.82);
              padding: 8px 10px; border-radius: 6px; }
#lama-panel h1 { font-size: 14px; margin: 0 0 4px; }
#lama-panel label { display: block; }
#lama-tip { position: fixed; display: none; pointer-events: none; background: #111a; padding: 2px 6px;
            border-radius: 4px; white-space: pre; }
#lama-timeline { position: absolute; left: 8px; right: 8px; bottom: 8px; background: rgba(20,24,32,.82);
                 padding: 6px 10px; border-radius: 6px; }
#lama-timeline input[type=range] { width: calc(100% - 80px); vertical-align: middle; }
#lama-status { white-space: pre; font-family: ui-monospace, monospace; margin-top: 4px; }
#lama-program { position: absolute; top: 8px; right: 8px; max-width: 38%; max-height: 60%; overflow: auto;
                background: rgba(20,24,32,.82); padding: 6px 8px; border-radius: 6px;
                font-family: ui-monospace, monospace; white-space: pre; }
#lama-program .line.current { background: #6a5a10; }
#lama-picked { font-family: ui-monospace, monospace; margin-top: 4px; }
"""


def page_html(scene: dict) -> str:
    """The page of ``scene`` as one HTML document."""
    title = html.escape(scene["title"])
    unit = html.escape(scene["unit_symbol"])
    toggles = []
    for key, label in (("uncertainty", "uncertainty (interaction volumes)"), ("grasps", "chosen grasps and their legal ranges"),
                       ("paths", "planned paths")):
        toggles.append(f'<label><input type="checkbox" id="lama-toggle-{key}"> {label}</label>')
    timeline = ""
    if scene.get("trace"):
        timeline = ('<div id="lama-timeline"><button id="lama-play" type="button">play / pause</button> '
                    '<input id="lama-time" type="range" min="0" value="0"><div id="lama-status"></div></div>')
    program = ""
    if scene.get("program"):
        lines = scene["program"]["text"].splitlines()
        body = "\n".join(f'<span class="line" data-line="{i}">{i:4d}  {html.escape(line)}</span>'
                         for i, line in enumerate(lines, 1))
        program = f'<div id="lama-program">{html.escape(scene["program"]["name"])}\n{body}</div>'
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{title} - lama view</title>",
        f"<style>{_STYLE.replace('BACKGROUND', scene['background'])}</style>",
        "</head><body>",
        '<canvas id="lama-canvas"></canvas>',
        f'<div id="lama-panel"><h1>{title}</h1><div>lengths in {unit}; hover for names, click to pick a feature</div>',
        *toggles,
        '<div id="lama-picked"></div></div>',
        program,
        timeline,
        '<div id="lama-tip"></div>',
        f'<script type="application/json" id="lama-scene">{_json_text(scene)}</script>',
        f'<script type="text/plain" id="lama-three-core">{_script_text(_vendor("three.core.js"))}</script>',
        f'<script type="text/plain" id="lama-three">{_script_text(_vendor("three.module.js"))}</script>',
        f'<script type="text/plain" id="lama-orbit">{_script_text(_vendor("OrbitControls.js"))}</script>',
        f'<script type="text/plain" id="lama-app">{_script_text(resources.files("lama.view").joinpath("page.js").read_text(encoding="utf-8"))}</script>',
        f"<!-- three.js {THREE_VERSION}, MIT licence: Copyright 2010-2026 three.js authors -->",
        f"<script>{_LOADER}</script>",
        "</body></html>",
    ]
    return "\n".join(p for p in parts if p) + "\n"


__all__ = ["THREE_FILES", "THREE_VERSION", "page_html"]
