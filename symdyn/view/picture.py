"""Pictures of a scene without a browser: a still (PNG, PDF, SVG) and an animation (MP4
through ffmpeg, GIF through Pillow), drawn with matplotlib's 3-D axes.

The chain is evaluated by :meth:`symdyn.view.scene.Scene.body_poses` (the viewer's own
product); simple solids are drawn as thick lines (cylinders) and box edges, STL meshes as
surfaces in stills (other mesh formats, and meshes in animations, as the line through the
joints), with joint axes, the tool frame, DH frames, named
frames (at most eight) and centres of mass.  matplotlib is the ``plot`` extra.
"""
from __future__ import annotations

import io
import logging
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..errors import SymdynError
from ..files import write_atomic

log = logging.getLogger(__name__)

PICTURE_SUFFIXES = (".png", ".pdf", ".svg")
ANIMATION_SUFFIXES = (".mp4", ".gif")
#: at most this many frames in an animation (evenly spaced in time)
MAX_ANIMATION_FRAMES = 90
#: at most this many triangles of each STL mesh in a still picture
MAX_PICTURE_TRIANGLES = 4000
_AXIS_COLOURS = ("#d03030", "#30a030", "#3050d0")


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as pyplot
    except ImportError:
        raise SymdynError("pictures need matplotlib (pip install 'symdyn[plot]')") from None
    return pyplot


def _cylinder_ends(pose, length):
    axis = pose[:3, 2] * (length / 2)
    return pose[:3, 3] - axis, pose[:3, 3] + axis


def _box_edges(pose, size):
    corners = np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                        for sz in (-0.5, 0.5)]) * np.asarray(size)
    world = corners @ pose[:3, :3].T + pose[:3, 3]
    edges = []
    for i in range(8):
        for j in range(i + 1, 8):
            if bin(i ^ j).count("1") == 1:
                edges.append((world[i], world[j]))
    return edges


def _hex(colour):
    if colour is None:
        return "#999999"
    return "#" + "".join(f"{int(round(255 * min(1, max(0, c)))):02x}" for c in colour[:3])


def strokes(scene, q, what=("axes", "tool", "dh", "named", "com")) -> list:
    """What is drawn of ``scene`` at ``q``, as ``[(points (k, 3), style)]`` in an order that
    does not depend on q (an animation updates the same lines): the line through the
    joints, solids (cylinders as thick lines, box edges, spheres as dots), joint axes,
    frames (three coloured lines each) and centres of mass (dots)."""
    poses = scene.body_poses(q)
    size = scene.scale
    meshed = {s.body for s in scene.shapes if s.kind == "mesh"}
    # the line through the joints (a floating base's virtual joints have none)
    joints = [0] + [k + 1 for k, joint in enumerate(scene.joints) if joint.visible]
    skeleton = np.array([poses[k][:3, 3] for k in joints] + [scene.tool_pose(q)[:3, 3]])
    drawn = [] if len(joints) == 1 else \
        [(skeleton, {"color": "#777777", "linewidth": 2.5 if meshed else 1.0})]
    for shape in scene.shapes:
        pose = poses[shape.body] @ shape.pose
        colour = _hex(shape.colour)
        if shape.kind == "cylinder" and shape.size[1] < shape.size[0]:     # a disc
            angles = np.linspace(0, 2 * np.pi, 25)
            circle = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(25)])
            drawn.append((circle * shape.size[0] @ pose[:3, :3].T + pose[:3, 3],
                          {"color": colour, "linewidth": 1.5}))
        elif shape.kind == "cylinder":
            width = max(1.5, 180 * shape.size[0] / size)
            drawn.append((np.array(_cylinder_ends(pose, shape.size[1])),
                          {"color": colour, "linewidth": width, "solid_capstyle": "round"}))
        elif shape.kind == "box":
            drawn += [(np.array(edge), {"color": colour, "linewidth": 1.2})
                      for edge in _box_edges(pose, shape.size)]
        elif shape.kind == "sphere":
            drawn.append((pose[None, :3, 3], {"color": colour, "marker": "o",
                                              "linestyle": "", "markersize": 6}))
    if "axes" in what:
        for k, joint in enumerate(scene.joints):
            if joint.visible:
                origin = poses[k + 1][:3, 3]
                direction = poses[k + 1][:3, :3] @ joint.axis * 0.22 * size
                drawn.append((np.array([origin - 0.3 * direction, origin + direction]),
                              {"color": "#e0a000", "linewidth": 2.0}))
    named = [m for m in scene.markers if m.group == "named"]
    for marker in scene.markers:
        if marker.group not in what or (marker.group == "named" and len(named) > 8):
            continue
        pose = poses[marker.body] @ marker.pose
        if marker.group == "com":
            drawn.append((pose[None, :3, 3], {"color": "black", "marker": "o",
                                              "linestyle": "", "markersize": 4}))
            continue
        length = size * (0.06 if marker.group == "named" else 0.1)
        for column, colour in enumerate(_AXIS_COLOURS):
            drawn.append((np.array([pose[:3, 3], pose[:3, 3] + pose[:3, column] * length]),
                          {"color": colour, "linewidth": 1.2}))
    return drawn


def draw(axes, scene, q, what=("axes", "tool", "dh", "named", "com")) -> list:
    """Draw ``scene`` at ``q`` into matplotlib 3-D ``axes``; returns the lines drawn, one
    per entry of :func:`strokes`."""
    return [axes.plot(*points.T, **style)[0] for points, style in strokes(scene, q, what)]


def _points(drawn) -> list:
    return [p for points, _ in drawn for p in points]


def _limits(axes, points, scale):
    points = np.array(points)
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2
    half = max(float((high - low).max()) / 2, 0.1 * scale) * 1.1
    for setter, c in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), centre):
        setter(c - half, c + half)
    axes.set_box_aspect((1, 1, 1))
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_zlabel("z (m)")


def _ground(axes, points, lines: int = 9) -> None:
    """A square grid under ``points`` (at their lowest z, or 0), in light grey."""
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 1e-3) * 0.8
    z = min(0.0, float(low[2]))
    for value in np.linspace(-half, half, lines):
        axes.plot([centre[0] - half, centre[0] + half], [centre[1] + value] * 2, [z, z],
                  color="#dddddd", linewidth=0.6)
        axes.plot([centre[0] + value] * 2, [centre[1] - half, centre[1] + half], [z, z],
                  color="#dddddd", linewidth=0.6)


def _figure(pyplot, size=(6.0, 6.0)):
    figure = pyplot.figure(figsize=size)
    axes = figure.add_subplot(projection="3d")
    axes.view_init(elev=22, azim=-55)
    return figure, axes


def stl_triangles(path, limit: int = MAX_PICTURE_TRIANGLES) -> np.ndarray:
    """The triangles of an STL file (binary or ASCII), (m, 3, 3) in the file's units, at
    most ``limit`` of them (every k-th); an unreadable file gives none."""
    raw = Path(path).read_bytes()
    triangles = None
    if len(raw) >= 84:
        count = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
        if 84 + 50 * count == len(raw):
            records = np.frombuffer(raw, dtype=np.dtype([("normal", "<f4", 3),
                                                         ("vertices", "<f4", (3, 3)),
                                                         ("attribute", "<u2")]),
                                    count=count, offset=84)
            triangles = records["vertices"].astype(float)
    if triangles is None:
        words = raw.decode("ascii", errors="replace").split()
        vertices = []
        for i, word in enumerate(words):
            if word == "vertex" and i + 3 < len(words):
                try:
                    vertices.append([float(v) for v in words[i + 1:i + 4]])
                except ValueError:
                    return np.zeros((0, 3, 3))
        vertices = np.array(vertices, dtype=float)
        triangles = vertices[:len(vertices) // 3 * 3].reshape(-1, 3, 3)
    stride = max(1, int(np.ceil(len(triangles) / limit)))
    return triangles[::stride]


def _draw_meshes(axes, scene, q) -> list:
    """The scene's STL meshes as grey surfaces (other formats stay lines); their points."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    poses = scene.body_poses(q)
    points = []
    for shape in scene.shapes:
        if shape.kind != "mesh" or scene.meshes[shape.mesh][0] != "stl":
            continue
        triangles = stl_triangles(scene.meshes[shape.mesh][1]) * np.asarray(shape.size)
        if not len(triangles):
            continue
        pose = poses[shape.body] @ shape.pose
        world = triangles @ pose[:3, :3].T + pose[:3, 3]
        colour = shape.colour[:3] if shape.colour is not None else (0.7, 0.7, 0.72)
        axes.add_collection3d(Poly3DCollection(world, facecolors=colour, edgecolor="none",
                                               shade=True))
        points.extend(world.reshape(-1, 3)[::max(1, len(world) // 200)])
    return points


def write_picture(scene, path, q=None, title: str | None = None, dpi: int = 150) -> Path:
    """A still of ``scene`` at ``q`` (default 0) with its frames, written to ``path``
    (PNG, PDF or SVG by the suffix)."""
    path = Path(path)
    if path.suffix.lower() not in PICTURE_SUFFIXES:
        raise SymdynError(f"a picture is {', '.join(PICTURE_SUFFIXES)}, got {path.name!r}")
    q = np.zeros(len(scene.coordinates)) if q is None else np.asarray(q, float)
    pyplot = _pyplot()
    figure, axes = _figure(pyplot)
    try:
        draw(axes, scene, q)
        _limits(axes, _points(strokes(scene, q)) + _draw_meshes(axes, scene, q),
                scene.scale)
        axes.set_title(title or (f"{scene.name} at rest" if not np.any(q) else scene.name),
                       fontsize=10)
        figure.tight_layout()
        _save(figure, path, dpi)
    finally:
        pyplot.close(figure)
    return path


def _save(figure, path, dpi):
    """Save atomically (a reader never sees half a picture)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, dpi=dpi, format=path.suffix.lower()[1:])
    write_atomic(path, buffer.getvalue())


def animation_frames(motion, count: int = MAX_ANIMATION_FRAMES) -> np.ndarray:
    """Indices of at most ``count`` samples of ``motion``, evenly spaced in time."""
    t = np.asarray(motion.t, float)
    if len(t) <= count:
        return np.arange(len(t))
    wanted = np.linspace(t[0], t[-1], count)
    return np.unique(np.clip(np.searchsorted(t, wanted), 0, len(t) - 1))


def write_animation_video(scene, motion, path, fps: int | None = None) -> Path:
    """The motion rendered offscreen to ``path``: MP4 (needs ffmpeg) or GIF (Pillow)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise SymdynError(f"an offscreen animation is {', '.join(ANIMATION_SUFFIXES)}, got "
                          f"{path.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise SymdynError("an MP4 animation needs ffmpeg (Debian: apt-get install ffmpeg); "
                          "a .gif or .html animation needs nothing more")
    pyplot = _pyplot()
    from matplotlib import animation
    indices = animation_frames(motion)
    t = np.asarray(motion.t, float)
    q = np.asarray(motion.q, float)
    duration = max(t[indices[-1]] - t[indices[0]], 1e-9)
    fps = fps or int(max(1, min(30, round(len(indices) / duration))))
    what = ("axes", "tool", "com")
    frames = [strokes(scene, q[i], what) for i in indices]
    figure, axes = _figure(pyplot, (5.0, 5.0))
    path_points = np.array([scene.tool_pose(q[i])[:3, 3] for i in indices])
    axes.plot(*path_points.T, color="#7040a0", linewidth=0.8)
    lines = draw(axes, scene, q[indices[0]], what)
    everything = [p for drawn in frames for p in _points(drawn)]
    _limits(axes, everything, scene.scale)
    # no tick labels (most of a 3-D frame's drawing time): a ground grid instead
    axes.set_axis_off()
    _ground(axes, np.array(everything))
    title = axes.set_title("", fontsize=10)

    def update(number):
        for line, (points, _) in zip(lines, frames[number]):
            line.set_data_3d(*points.T)
        title.set_text(f"{scene.name}   t = {t[indices[number]]:.2f} s")
        return lines

    movie = animation.FuncAnimation(figure, update, frames=len(indices), blit=False)
    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else \
        animation.FFMpegWriter(fps=fps, bitrate=1800)
    # rendered into a temporary file beside the target, then moved over it
    with tempfile.TemporaryDirectory(prefix=".symdyn-animation-") as folder:
        temporary = Path(folder) / f"motion{suffix}"
        try:
            movie.save(str(temporary), writer=writer, dpi=100)
        finally:
            pyplot.close(figure)
        write_atomic(path, temporary.read_bytes())
    log.info("wrote %s: %d frames at %d fps", path, len(indices), fps)
    return path
