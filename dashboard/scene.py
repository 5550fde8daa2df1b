"""The 3D scene of one tab: a side view of the vertical plane of flight (x forward, altitude up).

Scene axes are the model's: scene x = ground distance x [m], scene z = altitude h [m], scene y = 0
is the plane of flight (the camera looks at it from -y). One metre is one scene unit.

Pure geometry (:func:`path_geometry`, :func:`guide_segments`, :func:`robird_pose`, :func:`track_segments`)
turns a plan result into arrays; :class:`SceneView` owns the viser nodes and only assigns them:

* start A (blue) and goal B (red) as transform-control handles locked to the x-z plane (arrows
  only: the gizmo's plane squares are switched off);
* every feasible candidate in two line-segments nodes: ``/plan/lines`` holds the climbs (thick,
  coloured by energy), the switch points as black crosses (the seed's) and the dashed best-glide line
  through B and maximum-climb line from A; ``/plan/glides`` the glides (thin, the same colour lighter),
  so climb and glide tell apart at a glance;
* the best path (thick orange climb, dashed light-orange glide) and the inspected candidate (magenta,
  a hue no energy colour has), one node each, and an energy colour bar with its range;
* ground, a distance grid and labels for scale; a flight log's track (green, dashed: measured, not a
  plan); the low-poly Robird.

A re-plan updates three line nodes (climbs, glides, best path): every updated node is a new GPU
geometry in the browser, and with software WebGL each costs a noticeable part of the next frame.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.integrate import cumulative_trapezoid

from dashboard.figures import energy_rgb
from dashboard.robird_mesh import load_robird_mesh

__all__ = [
    "PathGeometry",
    "path_geometry",
    "candidate_segments",
    "two_tone",
    "polyline_segments",
    "simplified_segments",
    "warm_up",
    "dashed_segments",
    "guide_segments",
    "cross_segments",
    "robird_pose",
    "track_segments",
    "frame_camera",
    "SceneView",
    "ROBIRD_SCALE",
    "linear_u8",
]

#: The Robird is drawn this many times its size (1.1 m span in a few hundred metres of scene).
ROBIRD_SCALE = 40.0
START_COLOR = (40, 90, 230)
GOAL_COLOR = (220, 40, 40)
BEST_RGB = (255, 127, 14)
SELECTED_RGB = (231, 41, 138)  # magenta: no energy colour (Viridis) comes near it
LOG_RGB = (44, 160, 44)
FLOOR_RGB = (200, 30, 30)
_EMPTY = np.zeros((1, 2, 3), np.float32)  # a degenerate segment stands in for "nothing"
#: Per-vertex colours from the start for every node that gets per-vertex colours later: three.js
#: compiles a line material's shader for uniform *or* vertex colours, and a node created with a
#: uniform colour that was compiled before its first per-vertex update kept drawing every path in
#: plain white (light grey under the fog) for the life of the tab.
_EMPTY_COLORS = np.zeros((1, 2, 3), np.uint8)


def polyline_segments(x: np.ndarray, h: np.ndarray, y: float = 0.0) -> np.ndarray:
    """Segments (n-1, 2, 3) joining consecutive points (x, y, h)."""
    p = np.stack([np.asarray(x, float), np.full(len(x), y), np.asarray(h, float)], axis=-1)
    if p.shape[0] < 2:
        return np.zeros((0, 2, 3))
    return np.stack([p[:-1], p[1:]], axis=1)


def dashed_segments(p0: tuple[float, float], p1: tuple[float, float], dash_m: float = 6.0, y: float = 0.0) -> np.ndarray:
    """A dashed line from p0 to p1 (x, h) as segments (every other piece of length ``dash_m``)."""
    p0a, p1a = np.asarray(p0, float), np.asarray(p1, float)
    length = float(np.hypot(*(p1a - p0a)))
    n = max(int(length / dash_m), 1)
    f = np.linspace(0.0, 1.0, n + 1)
    pts = p0a[None, :] + f[:, None] * (p1a - p0a)[None, :]
    seg = np.stack([pts[:-1:2], pts[1::2]], axis=1) if n > 1 else np.stack([pts[:1], pts[1:2]], axis=1)
    return np.stack([seg[..., 0], np.full(seg.shape[:2], y), seg[..., 1]], axis=-1)


def cross_segments(x: np.ndarray, h: np.ndarray, size_m: float, y: float = -0.5) -> np.ndarray:
    """Two segments per point forming an X of half-size ``size_m`` (the seed's black crosses)."""
    x, h = np.asarray(x, float), np.asarray(h, float)
    d = size_m
    a = np.stack([np.stack([x - d, np.full_like(x, y), h - d], -1), np.stack([x + d, np.full_like(x, y), h + d], -1)], 1)
    b = np.stack([np.stack([x - d, np.full_like(x, y), h + d], -1), np.stack([x + d, np.full_like(x, y), h - d], -1)], 1)
    return np.concatenate([a, b]) if x.size else np.zeros((0, 2, 3))


def _pick(n: int, k: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(n, k)).round().astype(int)) if n > 0 else np.zeros(0, int)


def linear_u8(rgb: np.ndarray) -> np.ndarray:
    """sRGB colours (uint8) as the linear values three.js expects for per-vertex colours.

    viser hands vertex colours to three.js as they are, and three.js treats them as linear and encodes
    its output as sRGB: unconverted, every per-vertex colour would come out washed out (orange as pale
    yellow). Uniform colours are converted by three.js itself.
    """
    c = np.asarray(rgb, float) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.round(lin * 255.0).astype(np.uint8)


def _lighter(rgb: np.ndarray, f: float = 0.5) -> np.ndarray:
    return (rgb.astype(float) * (1 - f) + 255.0 * f).round().astype(np.uint8)


@dataclass
class PathGeometry:
    """Arrays for the path nodes: segments (N, 2, 3) [m] with per-point colours (N, 2, 3) uint8."""

    climb: np.ndarray
    climb_colors: np.ndarray
    glide: np.ndarray
    glide_colors: np.ndarray
    switches: np.ndarray
    energy_range_J: tuple[float, float]
    n_paths: int

    def merged(self, extra: list[tuple[np.ndarray, tuple[int, int, int]]] = ()) -> tuple[np.ndarray, np.ndarray]:
        """Every segment in one array (climbs, glides, black switch crosses, then ``extra`` lines)."""
        segs = [self.climb, self.glide, self.switches] + [np.asarray(e, np.float32).reshape(-1, 2, 3) for e, _ in extra]
        cols = [self.climb_colors, self.glide_colors, np.zeros(self.switches.shape, np.uint8)]
        cols += [np.broadcast_to(np.array(c, np.uint8), np.asarray(e).reshape(-1, 2, 3).shape) for e, c in extra]
        return (np.concatenate(segs).astype(np.float32),
                np.concatenate([np.asarray(c, np.uint8) for c in cols]).astype(np.uint8))


    def climbs_merged(self, extra: list[tuple[np.ndarray, tuple[int, int, int]]] = ()) -> tuple[np.ndarray, np.ndarray]:
        """The thick node: climbs, black switch crosses, then ``extra`` lines (the guides)."""
        return dataclasses.replace(self, glide=self.glide[:0], glide_colors=self.glide_colors[:0]).merged(extra)

    def glides_merged(self) -> tuple[np.ndarray, np.ndarray]:
        """The thin node: the glides only."""
        return self.glide.astype(np.float32), self.glide_colors.astype(np.uint8)


def _split_path(tr, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Decimated climb and glide segments of one trajectory; the switch point ends the climb exactly."""
    s = int(tr.switch_index)
    n = tr.t_s.size
    ci = _pick(s, max_points)
    gi = s + _pick(n - s, max_points)
    climb = polyline_segments(tr.x_m[ci], tr.h_m[ci]) if ci.size >= 2 else np.zeros((0, 2, 3))
    if s > 0 and gi.size:  # join the last climb sample to the first glide sample (the same point)
        gi = np.concatenate([[s - 1], gi])
    glide = polyline_segments(tr.x_m[gi], tr.h_m[gi]) if gi.size >= 2 else np.zeros((0, 2, 3))
    return climb, glide


@numba.njit(cache=True)
def _simplify(x, y, starts, ends, eps):  # pragma: no cover - compiled
    """Ramer-Douglas-Peucker on many polylines at once: keep[i] for the points that matter."""
    keep = np.zeros(x.size, np.bool_)
    stack = np.empty((x.size + 2, 2), np.int64)
    for p in range(starts.size):
        a0, b0 = starts[p], ends[p] - 1
        if b0 < a0:
            continue
        keep[a0] = True
        keep[b0] = True
        stack[0, 0], stack[0, 1] = a0, b0
        top = 1
        while top > 0:
            top -= 1
            a, b = stack[top, 0], stack[top, 1]
            if b - a < 2:
                continue
            dx, dy = x[b] - x[a], y[b] - y[a]
            length = (dx * dx + dy * dy) ** 0.5
            if length == 0.0:
                length = 1.0
            best, bi = -1.0, -1
            for k in range(a + 1, b):
                d = abs(dy * (x[k] - x[a]) - dx * (y[k] - y[a])) / length
                if d > best:
                    best, bi = d, k
            if best > eps:
                keep[bi] = True
                stack[top, 0], stack[top, 1] = a, bi
                stack[top + 1, 0], stack[top + 1, 1] = bi, b
                top += 2
    return keep


def simplified_segments(lines: list[tuple[np.ndarray, np.ndarray]], tol_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Segments (N, 2, 3) of many polylines (x, h), each simplified to within ``tol_m``, and the line of each.

    Fat lines cost software WebGL per segment: a climb is nearly straight and a glide bends only near
    its start, so a few segments per path draw it within a pixel.
    """
    lines = [(np.asarray(x, float), np.asarray(h, float)) for x, h in lines if len(x) >= 2]
    if not lines:
        return np.zeros((0, 2, 3), np.float32), np.zeros(0, int)
    n = np.array([len(x) for x, _ in lines])
    ends = np.cumsum(n)
    starts = ends - n
    x = np.concatenate([x for x, _ in lines])
    h = np.concatenate([h for _, h in lines])
    keep = np.nonzero(_simplify(x, h, starts, ends, float(tol_m)))[0]
    line_of = np.repeat(np.arange(len(lines)), n)[keep]
    same = line_of[:-1] == line_of[1:]
    a, b = keep[:-1][same], keep[1:][same]
    p = np.stack([x, np.zeros_like(x), h], axis=-1)
    return np.stack([p[a], p[b]], axis=1).astype(np.float32), line_of[:-1][same]


def path_geometry(result, tol_m: float | None = None, cross_m: float | None = None) -> PathGeometry:
    """Every feasible candidate's path: climbs coloured by energy, glides lighter, switch crosses.

    ``tol_m`` is the simplification tolerance (default: 1/500 of the A-B span, about a pixel).
    """
    ok = [] if result is None else [c for c in result.candidates if c.ok and c.trajectory is not None]
    energies = np.array([c.energy_J for c in ok], float)
    lo = float(np.min(energies)) if energies.size else 0.0
    hi = float(np.max(energies)) if energies.size else 1.0
    cols = energy_rgb(energies, lo, hi if hi > lo else lo + 1.0)
    span = 50.0
    if result is not None:
        (xa, ha), (xb, hb) = result.scenario.start_m, result.scenario.goal_m
        span = max(abs(xb - xa), abs(hb - ha), 50.0)
    tol_m = span / 500.0 if tol_m is None else tol_m
    cross_m = span / 350.0 if cross_m is None else cross_m
    climbs, glides, sx, sh = [], [], [], []
    for c in ok:
        tr = c.trajectory
        s = int(tr.switch_index)
        climbs.append((tr.x_m[:s], tr.h_m[:s]))
        glides.append((tr.x_m[max(s - 1, 0):], tr.h_m[max(s - 1, 0):]))  # from the switch point on
        if 0 < s < tr.t_s.size:
            sx.append(tr.x_m[s - 1])
            sh.append(tr.h_m[s - 1])
    keep = [i for i, (x, _) in enumerate(climbs) if len(x) >= 2]
    climb, ci = simplified_segments([climbs[i] for i in keep], tol_m)
    climb_cols = cols[np.asarray(keep, int)[ci]] if len(climb) else np.zeros((0, 3), np.uint8)
    keep_g = [i for i, (x, _) in enumerate(glides) if len(x) >= 2]
    glide, gi = simplified_segments([glides[i] for i in keep_g], tol_m)
    glide_cols = _lighter(cols[np.asarray(keep_g, int)[gi]]) if len(glide) else np.zeros((0, 3), np.uint8)
    return PathGeometry(climb=climb, climb_colors=np.repeat(climb_cols[:, None, :], 2, axis=1).astype(np.uint8),
                        glide=glide, glide_colors=np.repeat(glide_cols[:, None, :], 2, axis=1).astype(np.uint8),
                        switches=cross_segments(np.array(sx), np.array(sh), cross_m).astype(np.float32),
                        energy_range_J=(lo, hi), n_paths=len(ok))


def warm_up() -> None:
    """Compile (or load from the on-disk cache) the path simplification."""
    simplified_segments([(np.arange(3.0), np.zeros(3))], 0.1)


def candidate_segments(cand, max_points: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Climb and glide segments of one candidate (drawn thick for the best and the chosen one)."""
    if cand is None or cand.trajectory is None:
        return np.zeros((0, 2, 3)), np.zeros((0, 2, 3))
    return _split_path(cand.trajectory, max_points)


def two_tone(cand, rgb: tuple[int, int, int], y: float, max_points: int = 60,
             dashed_glide: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """One candidate's path as segments with colours: its climb in ``rgb``, its glide lighter (dashed:
    every other piece)."""
    c, g = candidate_segments(cand, max_points)
    if dashed_glide and len(g) > 1:
        g = g[::2]
    segs = np.concatenate([c, g]).astype(np.float32)
    segs[..., 1] = y
    cols = np.concatenate([np.broadcast_to(np.array(rgb, np.uint8), c.shape),
                           np.broadcast_to(_lighter(np.array(rgb)), g.shape)]).astype(np.uint8)
    return segs, cols


def colour_bar(lo_J: float, hi_J: float, x_m: float, h0_m: float, h1_m: float, n: int = 24,
               y: float = -1.5) -> tuple[np.ndarray, np.ndarray]:
    """A vertical energy colour bar (segments and colours) from ``h0_m`` (``lo_J``, dark) to ``h1_m``."""
    h = np.linspace(h0_m, h1_m, n + 1)
    segs = np.stack([np.stack([np.full(n, x_m), np.full(n, y), h[:-1]], -1),
                     np.stack([np.full(n, x_m), np.full(n, y), h[1:]], -1)], axis=1).astype(np.float32)
    e = np.linspace(lo_J, hi_J, n)
    rgb = energy_rgb(e, lo_J, hi_J if hi_J > lo_J else lo_J + 1.0)
    return segs, np.repeat(rgb[:, None, :], 2, axis=1).astype(np.uint8)


def guide_segments(result) -> dict[str, np.ndarray]:
    """Dashed guide lines: the best-glide line through B and the maximum-climb line from A.

    Both are straight lines of the model's steady slopes (``result.glide``, ``result.max_climb``) drawn
    over the span between A and B, extended a little; in the direction of travel (mirrored when B is
    behind A).
    """
    out: dict[str, np.ndarray] = {}
    if result is None:
        return out
    (xa, ha), (xb, hb) = result.scenario.start_m, result.scenario.goal_m
    sign = -1.0 if xb < xa else 1.0
    span = max(abs(xb - xa), 1.0)
    x0, x1 = xa - sign * 0.1 * span, xb + sign * 0.1 * span
    dash = span / 80.0
    if result.glide.exists and np.isfinite(result.glide.slope):
        k = result.glide.slope
        out["best_glide"] = dashed_segments((x0, hb + k * sign * (x0 - xb)), (x1, hb + k * sign * (x1 - xb)), dash)
    if result.max_climb.exists and np.isfinite(result.max_climb.slope):
        k = result.max_climb.slope
        out["max_climb"] = dashed_segments((xa, ha), (xb, ha + k * span), dash)
    return out


def robird_pose(result, cand, t_s: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Position (x, y, h) and orientation (wxyz) of the Robird flying ``cand`` at time ``t_s``.

    The body pitch is the model's held pitch: the candidate's climb pitch until the switch, then the
    best-glide pitch (``result.glide``); a mirrored plan flies towards -x.
    """
    if cand is None or cand.trajectory is None or cand.trajectory.t_s.size == 0:
        return None
    tr = cand.trajectory
    t = float(np.clip(t_s, tr.t_s[0], tr.t_s[-1]))
    x = float(np.interp(t, tr.t_s, tr.x_m))
    h = float(np.interp(t, tr.t_s, tr.h_m))
    i = int(np.clip(np.searchsorted(tr.t_s, t, side="right") - 1, 0, tr.t_s.size - 1))
    gliding = bool(tr.mode[i] == 1) and result is not None and result.kind != "glide-only"
    pitch = float(result.glide.pitch_rad if gliding else cand.pitch_rad)
    backwards = result is not None and result.mirrored
    # nose-up pitch about the scene's y axis: a rotation by -pitch (x towards +z); flying towards -x,
    # the bird is first turned about z by pi, and nose-up is then a rotation by +pitch
    a = (pitch if backwards else -pitch) / 2.0
    q_pitch = np.array([math.cos(a), 0.0, math.sin(a), 0.0])
    if backwards:
        q_yaw = np.array([0.0, 0.0, 0.0, 1.0])
        w1, x1, y1, z1 = q_pitch
        w2, x2, y2, z2 = q_yaw
        q = np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                      w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
    else:
        q = q_pitch
    return np.array([x, -2.0, h]), q


def track_segments(t_s: np.ndarray, speed_m_s: np.ndarray, altitude_m: np.ndarray, x0_m: float,
                   direction: float = 1.0, max_points: int = 400) -> np.ndarray:
    """A flight log's track in the plane: altitude against distance flown (its ground speed, integrated).

    Logs carry ground speed, not position; the track starts at ``x0_m`` and runs in ``direction``.
    """
    t = np.asarray(t_s, float)
    v = np.asarray(speed_m_s, float)
    if t.size < 2:
        return np.zeros((0, 2, 3))
    dist = cumulative_trapezoid(v, t, initial=0.0)
    i = _pick(t.size, max_points)
    return polyline_segments(x0_m + direction * dist[i], np.asarray(altitude_m, float)[i], y=-1.0)


def frame_camera(start_m: tuple[float, float], goal_m: tuple[float, float], fov_rad: float = math.radians(40.0),
                 aspect: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """Camera position and look-at point showing A, B and the ground from the side (-y).

    ``aspect`` is the 3D view's width over height; with the plot and control panels docked on both
    sides the view is narrower than tall on a laptop screen.
    """
    (xa, ha), (xb, hb) = start_m, goal_m
    x_lo, x_hi = min(xa, xb), max(xa, xb)
    h_lo, h_hi = 0.0, max(ha, hb, 10.0)
    w = (x_hi - x_lo) * 1.25 + 20.0
    h = (h_hi - h_lo) * 1.5 + 20.0
    d_w = (w / 2.0) / (math.tan(fov_rad / 2.0) * aspect)
    d_h = (h / 2.0) / math.tan(fov_rad / 2.0)
    d = max(d_w, d_h, 30.0)
    # when the width sets the distance the view is taller than needed: keep the ground near its bottom
    # edge rather than the empty space below it
    view_h = 2.0 * d * math.tan(fov_rad / 2.0)
    look = np.array([(x_lo + x_hi) / 2.0, 0.0, max((h_lo + h_hi) / 2.0, 0.36 * view_h - 10.0)])
    return look + np.array([0.0, -d, 0.0]), look


# --------------------------------------------------------------------------------------------------
# the viser nodes


class SceneView:
    """The scene nodes of one client; every method only assigns node state (call inside ``client.atomic()``)."""

    def __init__(self, scene, start_m: tuple[float, float], goal_m: tuple[float, float], details: bool = True):
        """The nodes a plan needs on screen at once; ``details=False`` leaves labels, distance ticks and the
        Robird to :meth:`add_details` (software WebGL lays out text and compiles their shaders slowly, and
        a new tab should show its paths first)."""
        self.scene = scene
        self._scale_key = None
        self._ticks: list = []
        self.bar_labels: list = []
        self.guide_label = self.track_label = self.robird = None
        self._span = (tuple(start_m), tuple(goal_m))
        s = scene
        # ground (a thin slab seen edge-on as a band) and a distance grid behind the plane of flight
        self.ground = s.add_box("/world/ground", dimensions=(6000.0, 60.0, 2.0), color=(150, 135, 105),
                                position=(0.0, 30.0, -1.0), cast_shadow=False, receive_shadow=False)
        # (line segments rather than viser's shader grid: that one costs software WebGL ~20x its frame rate)
        self.grid = s.add_line_segments("/world/grid", _EMPTY, (205, 205, 205), thickness=1.0, thickness_units="screen")
        # climbs, switch crosses and guide lines (thick); glides (thin); the best and the chosen path
        self.lines = s.add_line_segments("/plan/lines", _EMPTY, _EMPTY_COLORS, thickness=2.2, thickness_units="screen",
                                         visible=False)
        self.glides = s.add_line_segments("/plan/glides", _EMPTY, _EMPTY_COLORS, thickness=1.0,
                                          thickness_units="screen", visible=False)
        self.colour_bar = s.add_line_segments("/plan/colour_bar", _EMPTY, _EMPTY_COLORS, thickness=12.0,
                                              thickness_units="screen", visible=False)
        self.best = s.add_line_segments("/plan/best", _EMPTY, _EMPTY_COLORS, thickness=5.0, thickness_units="screen",
                                        visible=False)
        self.chosen = s.add_line_segments("/plan/chosen", _EMPTY, _EMPTY_COLORS, thickness=3.5, thickness_units="screen",
                                          visible=False)
        self.track = s.add_line_segments("/log/track", _EMPTY, LOG_RGB, thickness=2.5, thickness_units="screen",
                                         visible=False)
        # the minimum altitude (issue 13): a red dashed floor across the span, hidden at 0 (the ground)
        self.floor = s.add_line_segments("/plan/floor", _EMPTY, FLOOR_RGB, thickness=2.0, thickness_units="screen",
                                         visible=False)
        self.floor_label = None
        self._floor_key = None
        # start and goal: handles in the x-z plane, with a marker and a label that move with them
        lim = ((-5000.0, 5000.0), (0.0, 0.0), (0.0, 3000.0))
        # arrows only: the gizmo's plane squares were unexplained extra handles
        self.start = s.add_transform_controls("/start", scale=90.0, fixed=True, active_axes=(True, False, True),
                                              disable_rotations=True, disable_sliders=True, translation_limits=lim,
                                              position=(start_m[0], 0.0, start_m[1]), depth_test=False)
        self.goal = s.add_transform_controls("/goal", scale=90.0, fixed=True, active_axes=(True, False, True),
                                             disable_rotations=True, disable_sliders=True, translation_limits=lim,
                                             position=(goal_m[0], 0.0, goal_m[1]), depth_test=False)
        for name, color in (("/start", START_COLOR), ("/goal", GOAL_COLOR)):
            s.add_icosphere(f"{name}/marker", radius=2.5, color=color, subdivisions=2, cast_shadow=False)
        self._guide = None  # the best-glide label's position, kept until the label exists
        self._bar = None  # the colour bar's range and place, likewise
        if details:
            self.add_details()

    def add_details(self) -> None:
        """Labels, distance ticks and the Robird (idempotent)."""
        if self.robird is not None:
            return
        s = self.scene
        start_m, goal_m = self._span
        for name, text in (("/start", "A (start)"), ("/goal", "B (goal)")):
            s.add_label(f"{name}/label", text, position=(3.0, 0.0, 4.0), anchor="bottom-left")
        self.guide_label = s.add_label("/plan/guide_best_glide_label", "best glide through B", visible=False,
                                       font_screen_scale=0.8, anchor="bottom-left")
        self.track_label = s.add_label("/log/track_label", "log", visible=False, font_screen_scale=0.8,
                                       anchor="bottom-left")
        self.bar_labels = [s.add_label(f"/plan/colour_bar_{k}", "", visible=False, font_screen_scale=0.75,
                                       anchor="center-left") for k in ("lo", "hi", "title")]
        v, f = load_robird_mesh()
        self.robird = s.add_mesh_simple("/robird", v, f, color=(176, 124, 72), flat_shading=True, side="double",
                                        scale=ROBIRD_SCALE, position=(start_m[0], -2.0, start_m[1]), cast_shadow=False)
        self._scale_key = None
        self.update_scale(start_m, goal_m)
        self._show_guide_label()
        if self._bar is not None:
            self._show_bar_labels(*self._bar)

    # --- helpers ------------------------------------------------------------------------------

    @staticmethod
    def _set(node, segs: np.ndarray, colors=None) -> None:
        """Assign segments and their sRGB colours (sent linear, see :func:`linear_u8`) to a line node."""
        if segs is None or len(segs) == 0:
            if node.visible:
                node.visible = False
            return
        node.points = np.asarray(segs, np.float32)
        if colors is not None:
            node.colors = linear_u8(colors)
        if not node.visible:
            node.visible = True

    def update_scale(self, start_m, goal_m) -> None:
        """Distance and altitude labels every 50 / 25 m over the span of A and B (re-made when it grows)."""
        (xa, ha), (xb, hb) = start_m, goal_m
        step = 50.0 if max(abs(xb - xa), 1) <= 800 else 100.0
        x_lo = math.floor((min(xa, xb) - 0.25 * abs(xb - xa) - 20) / step) * step
        x_hi = math.ceil((max(xa, xb) + 0.25 * abs(xb - xa) + 20) / step) * step
        h_hi = math.ceil(max(ha, hb, 25.0) * 1.4 / 25.0) * 25.0
        key = (x_lo, x_hi, h_hi, step)
        if key == self._scale_key:
            return
        self._scale_key = key
        for t in self._ticks:
            t.remove()
        self._ticks = []
        xs = np.arange(x_lo, x_hi + 0.5 * step, step)
        hs = np.arange(25.0, h_hi + 1.0, 25.0)
        vertical = [((x, 10.0, 0.0), (x, 10.0, h_hi)) for x in xs]
        horizontal = [((x_lo, 10.0, h), (x_hi, 10.0, h)) for h in hs]
        self.grid.points = np.array(vertical + horizontal, np.float32)
        for i, x in enumerate(xs):
            self._ticks.append(self.scene.add_label(f"/world/xtick_{i}", f"{x:.0f} m", position=(float(x), -1.0, -3.0),
                                                    anchor="top-center", font_screen_scale=0.75))
        for i, h in enumerate(hs):
            self._ticks.append(self.scene.add_label(f"/world/htick_{i}", f"{h:.0f} m", position=(float(x_lo), -1.0, float(h)),
                                                    anchor="center-right", font_screen_scale=0.75))

    # --- drawing ------------------------------------------------------------------------------

    def set_handles(self, start_m, goal_m) -> None:
        """Move the handles (after typed coordinates); a handle being dragged already sits there."""
        for node, (x, h) in ((self.start, start_m), (self.goal, goal_m)):
            p = node.position
            if abs(p[0] - x) > 1e-6 or abs(p[2] - h) > 1e-6:
                node.position = (float(x), 0.0, float(h))

    def show_plan(self, result, show_candidates: bool = True) -> PathGeometry:
        """Climbs, switch crosses and guides in one node, glides in another, the best path in a third."""
        geo = path_geometry(result)
        if not show_candidates:
            geo = dataclasses.replace(geo, climb=geo.climb[:0], climb_colors=geo.climb_colors[:0], glide=geo.glide[:0],
                                      glide_colors=geo.glide_colors[:0], switches=geo.switches[:0])
        guides = guide_segments(result)
        extra = [(guides[k], c) for k, c in (("best_glide", (90, 90, 90)), ("max_climb", (200, 60, 60))) if k in guides]
        self._set(self.lines, *geo.climbs_merged(extra))
        self._set(self.glides, *geo.glides_merged())
        self._set(self.best, *two_tone(None if result is None else result.best, BEST_RGB, -0.6, dashed_glide=True))
        g = guides.get("best_glide")
        self._guide = tuple(float(v) for v in g[0, 0]) if g is not None and len(g) else None
        self._show_guide_label()
        self._show_colour_bar(result, geo)
        if result is not None:
            self._span = (tuple(result.scenario.start_m), tuple(result.scenario.goal_m))
            if self.robird is not None:
                self.update_scale(*self._span)
        return geo

    def _show_guide_label(self) -> None:
        if self.guide_label is None:
            return
        if self._guide is not None:
            self.guide_label.position = self._guide
            self.guide_label.visible = True
        elif self.guide_label.visible:
            self.guide_label.visible = False

    def _show_colour_bar(self, result, geo: PathGeometry) -> None:
        """The energy colour bar left of the span, over the upper half of the framed height."""
        if result is None or geo.n_paths < 2 or not geo.energy_range_J[1] > geo.energy_range_J[0]:
            self._set(self.colour_bar, None)
            self._bar = None
            for lab in self.bar_labels:
                if lab.visible:
                    lab.visible = False
            return
        (xa, ha), (xb, hb) = result.scenario.start_m, result.scenario.goal_m
        span = max(abs(xb - xa), 50.0)
        top = max(ha, hb, 10.0) * 1.5 + 10.0
        x = min(xa, xb) - 0.09 * span
        h0, h1 = 0.45 * top, 0.9 * top
        lo, hi = geo.energy_range_J
        self._set(self.colour_bar, *colour_bar(lo, hi, x, h0, h1))
        self._bar = (lo, hi, x, h0, h1, top, span)
        self._show_bar_labels(*self._bar)

    def _show_bar_labels(self, lo, hi, x, h0, h1, top, span) -> None:
        for lab, text, h in zip(self.bar_labels, (f"{lo:.0f} J", f"{hi:.0f} J", "energy of each path"),
                                (h0, h1, h1 + 0.08 * top)):
            lab.text = text
            lab.position = (x + 0.012 * span, -1.5, h)
            if not lab.visible:
                lab.visible = True

    def show_floor(self, min_altitude_m: float, start_m, goal_m) -> None:
        """The minimum altitude as a red dashed line from a quarter span before A to a quarter after B,
        labelled; nothing at 0 m (the ground is the floor then)."""
        h = float(min_altitude_m)
        (xa, _), (xb, _) = start_m, goal_m
        span = max(abs(xb - xa), 50.0)
        x0, x1 = min(xa, xb) - 0.25 * span, max(xa, xb) + 0.25 * span
        key = (h, x0, x1)
        if key == self._floor_key:
            return
        self._floor_key = key
        if not h > 0.0:
            self._set(self.floor, None)
            if self.floor_label is not None and self.floor_label.visible:
                self.floor_label.visible = False
            return
        segs = dashed_segments((x0, h), (x1, h), dash_m=max(span / 60.0, 2.0), y=-0.4)
        self.floor.points = np.asarray(segs, np.float32)
        if not self.floor.visible:
            self.floor.visible = True
        text = f"min. altitude {h:g} m"
        if self.floor_label is None:
            self.floor_label = self.scene.add_label("/plan/floor_label", text, position=(x0, -1.0, h),
                                                    font_screen_scale=0.8, anchor="bottom-left")
        else:
            self.floor_label.text = text
            self.floor_label.position = (x0, -1.0, h)
            self.floor_label.visible = True

    def show_selected(self, cand) -> None:
        self._set(self.chosen, *two_tone(cand, SELECTED_RGB, -0.3, dashed_glide=True))

    def show_track(self, segs: np.ndarray | None, label: str = "") -> None:
        """A log's track, dashed (every other segment): measured, not a planned route."""
        dashed = None if segs is None else segs[::2]
        self._set(self.track, dashed)
        if self.track_label is None:
            self.add_details()
        if segs is not None and len(segs):
            self.track_label.text = label
            self.track_label.position = tuple(float(v) for v in segs[-1, 1])
            self.track_label.visible = True
        else:
            self.track_label.visible = False

    def show_robird(self, result, cand, t_s: float, scale: float = ROBIRD_SCALE) -> None:
        self.add_details()
        pose = robird_pose(result, cand, t_s)
        if pose is None:
            self.robird.visible = False
            return
        self.robird.position, self.robird.wxyz = pose
        if self.robird.scale != scale:
            self.robird.scale = scale
        self.robird.visible = True
