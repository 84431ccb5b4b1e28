"""A robot's shape for a 3-D view, robot-independent: primitives, frames and their messages.

A robot's shape module (esd_robot.shape, delta_robot.shape, urchin_robot.shape) computes,
from the same kinematics its graph uses, a list of :class:`Lines` and :class:`Spheres` in
named frames, plus the :class:`Frame` transforms between them. Here they become the
standard messages a viewer reads (visualization_msgs/MarkerArray, tf2_msgs/TFMessage), and
:func:`render_png` draws a MarkerArray with matplotlib, so the shape can be looked at
without a viewer. Pure numpy apart from the message classes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

Colour = tuple[float, float, float, float]
GHOST_ALPHA = 0.35          # the setpoint's ghost beside the measured shape


@dataclass
class Lines:
    """A polyline through ``points`` (N, 3), m; ``pairs``: disjoint segments (0-1, 2-3 ...)."""
    name: str
    frame: str
    points: np.ndarray
    colour: Colour
    width: float = 0.001
    pairs: bool = False


@dataclass
class Spheres:
    """Spheres at ``centres`` (N, 3), m, of one ``diameter``; ``colours`` (N, 4) or one."""
    name: str
    frame: str
    centres: np.ndarray
    diameter: float
    colour: Colour
    colours: np.ndarray | None = None


Primitive = Lines | Spheres


@dataclass
class Frame:
    """The transform of ``child`` in ``parent``: a point x in child is R x + t in parent."""
    parent: str
    child: str
    translation: np.ndarray
    rotation: Rotation = field(default_factory=Rotation.identity)


def ghost(prims: Iterable[Primitive]) -> list[Primitive]:
    """The setpoint's look: the same primitives, translucent."""
    out: list[Primitive] = []
    for p in prims:
        c = (*p.colour[:3], p.colour[3] * GHOST_ALPHA)
        if isinstance(p, Lines):
            out.append(Lines(p.name, p.frame, p.points, c, p.width, p.pairs))
        else:
            cs = None if p.colours is None else np.column_stack(
                [p.colours[:, :3], p.colours[:, 3] * GHOST_ALPHA])
            out.append(Spheres(p.name, p.frame, p.centres, p.diameter, c, cs))
    return out


# ------------------------------------------------------------------ messages
def transform_msg(f: Frame, stamp: Any) -> Any:
    from geometry_msgs.msg import TransformStamped
    m = TransformStamped()
    m.header.stamp = stamp
    m.header.frame_id, m.child_frame_id = f.parent, f.child
    t = m.transform.translation
    t.x, t.y, t.z = (float(v) for v in f.translation)
    q = f.rotation.as_quat()                       # x, y, z, w
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = (float(v) for v in q)
    return m


def tf_message(frames: Sequence[Frame], stamp: Any) -> Any:
    from tf2_msgs.msg import TFMessage
    return TFMessage(transforms=[transform_msg(f, stamp) for f in frames])


class MarkerCache:
    """The MarkerArray of a shape, kept between updates: one Marker per primitive, made the
    first time and then updated in place (stamp, colour, points), since building rosidl
    messages is most of a viewer's CPU. Ids are the primitive's index in its group, so each
    update replaces the previous one in a viewer (ADD with the same ns and id). A marker
    that an update no longer has (a group gone, e.g. the setpoint ghost once it matches, or
    fewer primitives) goes out once more as DELETE, so a viewer drops it, then leaves the
    array."""

    def __init__(self) -> None:
        from visualization_msgs.msg import MarkerArray
        self.array = MarkerArray()
        self._by_key: dict[tuple[str, int], Any] = {}
        self._deleting = False           # the array holds DELETE markers sent last time

    def _marker(self, key: tuple[str, int]) -> Any:
        from visualization_msgs.msg import Marker
        m = self._by_key.get(key)
        if m is None:
            m = self._by_key[key] = Marker()
            m.ns, m.id, m.action = key[0], key[1], Marker.ADD
            m.pose.orientation.w = 1.0
            self.array.markers.append(m)
        return m

    def update(self, groups: dict[str, Sequence[Primitive]], stamp: Any) -> Any:
        from geometry_msgs.msg import Point
        from std_msgs.msg import ColorRGBA
        from visualization_msgs.msg import Marker
        if self._deleting:               # sent as DELETE last time: gone now
            self.array.markers = [m for m in self.array.markers if m.action == Marker.ADD]
            self._deleting = False
        seen = set()
        for ns, prims in groups.items():
            for i, p in enumerate(prims):
                key = (f'{ns}/{p.name}', i)
                seen.add(key)
                m = self._marker(key)
                m.header.stamp = stamp
                m.header.frame_id = p.frame
                c = m.color
                c.r, c.g, c.b, c.a = (float(v) for v in p.colour)
                if isinstance(p, Lines):
                    m.type = Marker.LINE_LIST if p.pairs else Marker.LINE_STRIP
                    m.scale.x = float(p.width)
                    pts = p.points
                else:
                    m.type = Marker.SPHERE_LIST
                    m.scale.x = m.scale.y = m.scale.z = float(p.diameter)
                    pts = p.centres
                    if p.colours is not None:
                        cs = m.colors
                        while len(cs) < len(p.colours):
                            cs.append(ColorRGBA())
                        del cs[len(p.colours):]
                        for ci, v in zip(cs, p.colours.tolist()):
                            ci.r, ci.g, ci.b, ci.a = v
                        m.colors = cs
                out = m.points
                while len(out) < len(pts):
                    out.append(Point())
                del out[len(pts):]
                for q, (x, y, z) in zip(out, pts.tolist()):
                    q.x, q.y, q.z = x, y, z
                m.points = out
        for key in [k for k in self._by_key if k not in seen]:
            self._by_key.pop(key).action = Marker.DELETE
            self._deleting = True
        return self.array


def marker_array(groups: dict[str, Sequence[Primitive]], stamp: Any) -> Any:
    """One MarkerArray of ``groups`` (marker namespace, e.g. measured or setpoint -> its
    primitives), made afresh (MarkerCache keeps one between updates)."""
    return MarkerCache().update(groups, stamp)


# ------------------------------------------------------------------ rendering
def _transform_of(tf: dict[str, tuple[str, np.ndarray, np.ndarray]], frame: str,
                  root: str) -> tuple[np.ndarray, np.ndarray]:
    """(R, t) of ``frame`` in ``root`` from child -> (parent, R, t)."""
    R, t = np.eye(3), np.zeros(3)
    seen = 0
    while frame != root:
        if frame not in tf or seen > 64:
            raise LookupError(f'no transform from {frame} to {root}')
        parent, Rp, tp = tf[frame]
        R, t = Rp @ R, Rp @ t + tp
        frame, seen = parent, seen + 1
    return R, t


def tf_tree(msgs: Iterable[Any]) -> dict[str, tuple[str, np.ndarray, np.ndarray]]:
    """child -> (parent, R, t) from TFMessages (the last transform of each child wins)."""
    tree = {}
    for msg in msgs:
        for ts in msg.transforms:
            q, p = ts.transform.rotation, ts.transform.translation
            tree[ts.child_frame_id] = (ts.header.frame_id,
                                       Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix(),
                                       np.array([p.x, p.y, p.z]))
    return tree


def marker_points(marker: Any, tree: dict, root: str) -> np.ndarray:
    """A marker's points (N, 3) in ``root``, m."""
    R, t = _transform_of(tree, marker.header.frame_id, root)
    pts = np.array([[p.x, p.y, p.z] for p in marker.points]).reshape(-1, 3)
    return pts @ R.T + t


def render_png(markers: Any, tfs: Iterable[Any], root: str, path: Path, title: str,
               scale: float = 1000.0, unit: str = 'mm') -> None:
    """Draw a MarkerArray (its LINE_STRIP, LINE_LIST and SPHERE_LIST markers) in ``root``
    with matplotlib 3-D, lengths times ``scale`` (default: mm); the view a reviewer can
    look at without Foxglove."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from visualization_msgs.msg import Marker
    tree = tf_tree(tfs)
    fig = plt.figure(figsize=(6.4, 6.0))
    ax = fig.add_subplot(projection='3d')
    every = []
    for m in markers.markers:
        pts = marker_points(m, tree, root) * scale
        if len(pts) == 0:
            continue
        every.append(pts)
        rgba = (m.color.r, m.color.g, m.color.b, max(m.color.a, 0.15))
        if m.type == Marker.LINE_STRIP:
            ax.plot(*pts.T, color=rgba, linewidth=max(1.0, m.scale.x * scale * 0.8))
        elif m.type == Marker.LINE_LIST:
            for a, b in zip(pts[0::2], pts[1::2]):
                ax.plot(*np.array([a, b]).T, color=rgba,
                        linewidth=max(1.0, m.scale.x * scale * 0.8))
        elif m.type == Marker.SPHERE_LIST:
            cs = [(c.r, c.g, c.b, max(c.a, 0.15)) for c in m.colors] or [rgba]
            ax.scatter(*pts.T, color=cs if len(cs) == len(pts) else rgba,
                       s=max(4.0, (m.scale.x * scale) ** 2 * 0.6), depthshade=False)
    if every:
        allp = np.vstack(every)
        lo, hi = allp.min(0), allp.max(0)
        mid, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-6)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_xlabel(f'x ({unit})')
    ax.set_ylabel(f'y ({unit})')
    ax.set_zlabel(f'z ({unit})')
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
