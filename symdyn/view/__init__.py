"""See the robot: a 3-D view of any model and its motion.

- :func:`show` writes a self-contained HTML page (three.js bundled, nothing fetched) with
  the model at q: URDF meshes where found, else simple solids; joint axes, named frames,
  centres of mass and DH frames (toggleable), joint sliders, names on hover; in Jupyter the
  returned path shows the page inline.
- :func:`write_animation` writes a motion as the same page with a timeline (``.html``) or
  rendered offscreen (``.mp4``, ``.gif``); :func:`write_picture` a still (PNG, PDF).

Each kind's scene (:mod:`symdyn.view.scene`) is registered in :mod:`symdyn.registry`
(slot ``scene``); the layer reads models (``model``, ``io``) and joint frames
(``numeric``).
"""
from __future__ import annotations

import html
import logging
import webbrowser
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import registry
from ..errors import SymdynError
from ..files import write_atomic
from ..io.load import load_robot
from .page import THREE_VERSION, render_page, scene_data
from .picture import ANIMATION_SUFFIXES, PICTURE_SUFFIXES, write_animation_video, write_picture
from .scene import Scene, manipulator_scene, quadrotor_scene
from .visuals import read_visuals

log = logging.getLogger(__name__)

registry.register("manipulator", scene=manipulator_scene)
registry.register("quadrotor", scene=quadrotor_scene)

#: an HTML animation keeps at most this many samples per second of motion
HTML_RATE = 60.0


@dataclass(frozen=True)
class Motion:
    """A motion to show: times t (N,) in s and the scene's coordinates q (N, n) at each
    (a manipulator's joint positions; a quadrotor's x, y, z, phi, theta, psi)."""

    t: np.ndarray
    q: np.ndarray

    def __post_init__(self):
        t, q = np.asarray(self.t, dtype=float), np.asarray(self.q, dtype=float)
        if t.ndim != 1 or q.ndim != 2 or len(t) != len(q) or not len(t):
            raise SymdynError(f"a motion is t (N,) and q (N, n); got {t.shape} and {q.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
            raise SymdynError("the motion has non-finite values")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)

    def resampled(self, rate: float = HTML_RATE) -> "Motion":
        """The samples at least 1/``rate`` s apart (the first and the last kept)."""
        keep, last = [0], self.t[0]
        for index in range(1, len(self.t) - 1):
            if self.t[index] - last >= 1.0 / rate - 1e-12:
                keep.append(index)
                last = self.t[index]
        if len(self.t) > 1:
            keep.append(len(self.t) - 1)
        return Motion(self.t[keep], self.q[keep])


class ViewFile(str):
    """The path of a written page (a ``str``); in a Jupyter notebook it shows the page
    inline (an ``iframe`` holding the file's text)."""

    @property
    def path(self) -> Path:
        return Path(self)

    def _repr_html_(self) -> str:
        text = self.path.read_text(encoding="utf-8")
        return (f'<iframe srcdoc="{html.escape(text, quote=True)}" style="width: 100%; '
                'height: 520px; border: 1px solid #ddd;"></iframe>')


def model_of(robot_or_module, params=None, **load_options):
    """A model from a model, a bundled name or robot file, or a loaded generated module
    (by its robot's bundled name); free parameters given values by ``params`` (a dict)."""
    model = robot_or_module
    if isinstance(model, (str, Path)):
        model = load_robot(str(model), **load_options)
    elif not hasattr(model, "kind") and hasattr(model, "name") and hasattr(model, "param_names"):
        model = load_robot(model.name)           # a generated module: its bundled robot
    missing = [name for name in getattr(model, "parameter_names", ())
               if name not in (params or {})]
    if missing and not hasattr(model, "substitute"):
        raise SymdynError(f"{model.name} has free parameters {', '.join(missing)}: a view "
                          "needs numbers")
    if missing:
        log.warning("%s: free parameters %s taken as 1 for the view (give params=, --params)",
                    model.name, ", ".join(missing))
    if params or missing:
        model = model.substitute({**{name: 1 for name in missing}, **dict(params or {})})
    return model


def scene_of(model, mesh_paths=(), meshes: bool = True) -> Scene:
    """The :class:`~symdyn.view.scene.Scene` of a model (by its kind)."""
    build = registry.slot(model, "scene", "a 3-D view")
    return build(model, mesh_paths=tuple(mesh_paths), meshes=meshes)


def _coordinates(scene, q):
    if q is None:
        return np.zeros(len(scene.coordinates))
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (len(scene.coordinates),) or not np.all(np.isfinite(q)):
        raise SymdynError(f"{scene.name}: q must be {len(scene.coordinates)} finite numbers "
                          f"({', '.join(c.name for c in scene.coordinates)}), got {q.shape}")
    return q


def write_view(scene, path, q=None, motion=None) -> ViewFile:
    """Write the HTML page of ``scene`` at ``q`` (or with a :class:`Motion`) to ``path``."""
    path = Path(path)
    if path.suffix.lower() not in (".html", ".htm"):
        raise SymdynError(f"a view is an .html file, got {path.name!r}")
    q = _coordinates(scene, q)
    if motion is not None and motion.q.shape[1] != len(scene.coordinates):
        raise SymdynError(f"{scene.name}: the motion has {motion.q.shape[1]} coordinates, "
                          f"the model {len(scene.coordinates)}")
    write_atomic(path, render_page(scene, q, None if motion is None else motion.resampled()))
    return ViewFile(path)


def open_in_browser(path) -> bool:
    """Open a written page in the default browser; False where none could be started."""
    return webbrowser.open(Path(path).resolve().as_uri())


def show(robot_or_module, q=None, path=None, mesh_paths=(), params=None,
         open_browser: bool = False, **load_options) -> ViewFile:
    """Write the 3-D view of a robot at ``q`` and return its path.

    Parameters
    ----------
    robot_or_module : Robot, Quadrotor, str, Path or a loaded generated module
        A model, a bundled name or robot file (``.yaml``, ``.urdf``), or what
        :func:`symdyn.runtime.load` returned (its robot is loaded by name).
    q : array_like, (n,), optional
        Joint positions (rad, m); default 0.  A quadrotor's are x, y, z, phi, theta, psi.
    path : str or Path, optional
        The HTML file (default ``<name>_view.html`` in the current folder).
    mesh_paths : sequence of folders
        Where ``package://`` mesh names of a URDF are looked for (besides next to it).
    params : dict, optional
        Values of free parameters.
    open_browser : bool
        Also open it in the default browser.
    **load_options
        ``base``, ``tip``, ``locked``, ``strict`` for :func:`symdyn.load_robot`.

    Returns
    -------
    ViewFile
        The path written (a ``str``; shown inline in Jupyter).
    """
    model = model_of(robot_or_module, params, **load_options)
    scene = scene_of(model, mesh_paths)
    written = write_view(scene, path or f"{model.name}_view.html", q)
    if open_browser:
        open_in_browser(written)
    return written


def write_animation(scene, motion, path) -> Path:
    """A :class:`Motion` of ``scene`` as a page with a timeline (``.html``) or rendered
    offscreen (``.mp4``, needs ffmpeg; ``.gif``)."""
    suffix = Path(path).suffix.lower()
    if suffix in (".html", ".htm"):
        return write_view(scene, path, motion.q[0], motion)
    if suffix in ANIMATION_SUFFIXES:
        return write_animation_video(scene, motion, path)
    raise SymdynError(f"--animate: expected a .html, .mp4 or .gif file, got {Path(path).name!r}")


__all__ = ["ANIMATION_SUFFIXES", "Motion", "PICTURE_SUFFIXES", "Scene", "THREE_VERSION",
           "ViewFile", "model_of", "open_in_browser", "read_visuals", "render_page",
           "scene_data", "scene_of", "show", "write_animation", "write_picture", "write_view"]
