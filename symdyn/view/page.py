"""The self-contained HTML page of a scene: three.js (bundled in ``assets/``, MIT licence
in ``assets/LICENSE-three.txt``), the viewer script, the scene's numbers and its meshes
(base64), all in one file that works offline from ``file://``.

The ES modules are inlined as ``data:`` URLs behind an import map, so the page makes no
request other than to ``data:`` URLs.
"""
from __future__ import annotations

import base64
import html
import json
from importlib import resources

import numpy as np

from .._version import __version__

#: three.js release bundled in assets/ (npm package ``three``)
THREE_VERSION = "0.170.0"
_MODULES = {
    "three": "three.module.min.js",
    "three/addons/OrbitControls.js": "OrbitControls.js",
    "three/addons/STLLoader.js": "STLLoader.js",
    "three/addons/ColladaLoader.js": "ColladaLoader.js",
    "three/addons/OBJLoader.js": "OBJLoader.js",
    "three/addons/TGALoader.js": "TGALoader.js",
    "symdyn/viewer.js": "viewer.js",
}
#: ColladaLoader's one relative import, which a data: URL module cannot resolve
_RELATIVE_IMPORTS = {"'../loaders/TGALoader.js'": "'three/addons/TGALoader.js'"}

_STYLE = """
html, body { margin: 0; height: 100%; font: 13px system-ui, sans-serif; color: #222; }
#viewport { position: absolute; inset: 0; }
#viewport canvas { width: 100%; height: 100%; display: block; }
#panel { position: absolute; top: 8px; left: 8px; background: rgba(255,255,255,0.88);
         padding: 8px 10px; border-radius: 6px; max-height: 92vh; overflow: auto;
         box-shadow: 0 1px 4px rgba(0,0,0,0.2); }
#panel summary { font-size: 14px; margin: 0 0 6px 0; cursor: pointer; }
#toggles label { display: block; }
.slider { display: grid; grid-template-columns: 9em 12em 6em; align-items: center; gap: 4px; }
.slider span:first-child { overflow: hidden; text-overflow: ellipsis; white-space: nowrap; }
.value { font-variant-numeric: tabular-nums; text-align: right; }
#motion { display: none; margin-top: 6px; }
#timeline { width: 20em; }
#tip { position: fixed; display: none; pointer-events: none; background: #222; color: #fff;
       padding: 2px 6px; border-radius: 3px; }
#status { color: #a00; }
#credit { position: absolute; right: 8px; bottom: 6px; color: #888; font-size: 11px; }
"""

_BODY = """<div id="viewport"></div>
<div id="panel"><details open><summary><b>{title}</b></summary>
<div id="toggles"></div>
<div id="sliders"></div>
<div id="motion"><button id="play">play</button>
<select id="speed"><option value="0.25">0.25x</option><option value="0.5">0.5x</option>
<option value="1" selected>1x</option><option value="2">2x</option><option value="4">4x</option>
</select> <span id="time"></span><br><input id="timeline" type="range" min="0" max="0"
step="1" value="0"></div></details>
<div id="status"></div></div>
<div id="tip"></div>
<div id="credit">symdyn {version} &middot; three.js r{three} (MIT)</div>
"""


def _asset(name: str) -> str:
    return resources.files("symdyn.view").joinpath("assets", name).read_text(encoding="utf-8")


def _module_url(name: str) -> str:
    text = _asset(name)
    for old, new in _RELATIVE_IMPORTS.items():
        text = text.replace(old, new)
    return "data:text/javascript;base64," + base64.b64encode(text.encode()).decode("ascii")


def _matrix(matrix) -> list:
    return [float(v) for v in np.asarray(matrix, dtype=float).reshape(16)]


def scene_data(scene, q=None, motion=None) -> dict:
    """The scene as JSON-ready numbers (matrices row-major, 16 numbers), with its meshes
    read and base64-encoded, at coordinates ``q`` (default 0) or with a ``motion``
    (:class:`symdyn.view.motion.Motion`)."""
    q = np.zeros(len(scene.coordinates)) if q is None else np.asarray(q, dtype=float)
    meshes = {}
    for key, (kind, path) in scene.meshes.items():
        meshes[key] = {"format": kind, "data": base64.b64encode(path.read_bytes()).decode()}
    data = {
        "title": f"{scene.name} (symdyn)",
        "name": scene.name,
        "kind": scene.kind,
        "scale": scene.scale,
        "coordinates": [{"name": c.name, "lower": c.lower, "upper": c.upper,
                         "prismatic": c.prismatic, "value": float(v)}
                        for c, v in zip(scene.coordinates, q)],
        "joints": [{"name": j.name, "constant": _matrix(j.constant),
                    "axis": [float(v) for v in j.axis], "prismatic": j.prismatic,
                    "coordinate": j.coordinate, "visible": j.visible} for j in scene.joints],
        "bodies": list(scene.bodies),
        "shapes": [{"body": s.body, "kind": s.kind, "pose": _matrix(s.pose),
                    "size": [float(v) for v in s.size], "label": s.label,
                    "colour": None if s.colour is None else [float(c) for c in s.colour],
                    "mesh": s.mesh} for s in scene.shapes],
        "markers": [{"name": m.name, "body": m.body, "pose": _matrix(m.pose),
                     "group": m.group, "label": m.label} for m in scene.markers],
        "meshes": meshes,
        "motion": None,
    }
    if motion is not None:
        data["motion"] = {"t": [float(t) for t in motion.t],
                          "q": [[float(v) for v in row] for row in motion.q]}
    return data


def render_page(scene, q=None, motion=None) -> str:
    """The HTML text of ``scene`` (see the module docstring)."""
    data = scene_data(scene, q, motion)
    imports = {"imports": {specifier: _module_url(name) for specifier, name in _MODULES.items()}}
    # no "<" inside the script element ("</script>" or "<!--" in a label): JSON's escape
    scene_json = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
    title = html.escape(data["title"])
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<!-- {title}: written by symdyn {__version__}; three.js r{THREE_VERSION}, MIT "
        "licence (c) 2010-2024 three.js authors, bundled -->",
        f"<title>{title}</title>",
        f"<style>{_STYLE}</style>",
        f'<script type="importmap">{json.dumps(imports)}</script>',
        "</head><body>",
        _BODY.format(title=title, version=__version__, three=THREE_VERSION.split(".")[1]),
        f'<script type="application/json" id="symdyn-scene">{scene_json}</script>',
        '<script type="module">import "symdyn/viewer.js";</script>',
        "</body></html>",
        ""])
