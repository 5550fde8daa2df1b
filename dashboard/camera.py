"""One tab's camera: a side view of the plane of flight, locked by default, and framing A and B.

The locked side view pans and zooms in the vertical plane only: the mouse's left and right buttons
and one finger pan, the wheel, the middle button and two fingers zoom, and the view direction is
held perpendicular to the plane (azimuth and polar angle pinned, so neither a drag on empty canvas
nor the arrow keys can turn it oblique). The toggle frees the orbit for a 3D look.

viser has no server-side switch for its camera controls (``camera-controls`` in the browser); the
lock is a few lines of JavaScript sent to this tab alone with viser's ``RunJavascriptMessage`` (the
message viser itself uses to load plotly.js), kept here in one place.

Framing sets the position *before* the look-at point: viser's ``camera.position`` setter moves the
look-at point along with it, so the other order aimed at the old target shifted by the move (the
"blank view after Frame A and B" of issue 14), and restores the up direction an orbit may have tilted.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dashboard.scene import frame_camera

__all__ = ["CameraView", "lock_js", "visible_in_view"]

# camera-controls' ACTION flags are read from the controls object itself; the literal numbers are
# only a fallback for a build that hides them.
_LOCK_JS = """
(function apply(tries) {
  const m = window.__viserMutable;
  const cc = m && m.cameraControl;
  if (!cc) { if (tries < 200) setTimeout(() => apply(tries + 1), 50); return; }
  const A = (cc.constructor && cc.constructor.ACTION) || {ROTATE: 1, TRUCK: 2, DOLLY: 16, TOUCH_ROTATE: 64,
             TOUCH_TRUCK: 128, TOUCH_DOLLY_TRUCK: 4096, TOUCH_DOLLY_ROTATE: 32768};
  window.__robirdSideView = LOCKED;
  if (LOCKED) {
    // the nearest equivalent of the side view's azimuth (pi/2 with viser's z-up world), so no spin
    const t = Math.PI / 2 + 2 * Math.PI * Math.round((cc.azimuthAngle - Math.PI / 2) / (2 * Math.PI));
    cc.minAzimuthAngle = t; cc.maxAzimuthAngle = t;
    cc.minPolarAngle = Math.PI / 2; cc.maxPolarAngle = Math.PI / 2;
    cc.mouseButtons.left = A.TRUCK; cc.mouseButtons.right = A.TRUCK;
    cc.mouseButtons.middle = A.DOLLY; cc.mouseButtons.wheel = A.DOLLY;
    cc.touches.one = A.TOUCH_TRUCK; cc.touches.two = A.TOUCH_DOLLY_TRUCK; cc.touches.three = A.TOUCH_TRUCK;
  } else {
    cc.minAzimuthAngle = -Infinity; cc.maxAzimuthAngle = Infinity;
    cc.minPolarAngle = 0; cc.maxPolarAngle = Math.PI;
    cc.mouseButtons.left = A.ROTATE; cc.mouseButtons.right = A.TRUCK;
    cc.mouseButtons.middle = A.DOLLY; cc.mouseButtons.wheel = A.DOLLY;
    cc.touches.one = A.TOUCH_ROTATE; cc.touches.two = A.TOUCH_DOLLY_TRUCK; cc.touches.three = A.TOUCH_TRUCK;
  }
})(0);
"""


def lock_js(locked: bool) -> str:
    """The JavaScript that locks (or frees) this tab's camera controls."""
    return _LOCK_JS.replace("LOCKED", "true" if locked else "false")


def visible_in_view(points: np.ndarray, position: np.ndarray, look_at: np.ndarray, up: np.ndarray, fov_rad: float,
                    aspect: float, margin: float = 0.92) -> bool:
    """Whether every point (N, 3) lies inside ``margin`` of a perspective view (and in front of it)."""
    pos = np.asarray(position, float)
    fwd = np.asarray(look_at, float) - pos
    n = np.linalg.norm(fwd)
    if not (np.isfinite(n) and n > 0):
        return False
    fwd /= n
    right = np.cross(fwd, np.asarray(up, float))
    if np.linalg.norm(right) < 1e-9:
        return False
    right /= np.linalg.norm(right)
    upv = np.cross(right, fwd)
    d = np.atleast_2d(np.asarray(points, float)) - pos
    z = d @ fwd
    if np.any(z <= 0):
        return False
    ty = math.tan(fov_rad / 2.0)
    x = (d @ right) / (z * ty * aspect)
    y = (d @ upv) / (z * ty)
    return bool(np.all(np.abs(x) <= margin) & np.all(np.abs(y) <= margin))


class CameraView:
    """The camera of one client (``client.camera``): locked side view, framing, following A and B."""

    def __init__(self, client: Any, locked: bool = True):
        self.client = client
        self.locked = bool(locked)
        self._framed: tuple | None = None  # (A, B, aspect, position, look-at) of the last framing
        self._recent_poses: list[tuple[np.ndarray, np.ndarray]] = []  # (position, look-at) of the last two framings
        client.camera.on_update(self._moved)

    def _moved(self, cam) -> None:
        """Re-frame when the canvas changed shape (a panel docked, minimized or resized) and the view is
        still the one framed last: the framing depends on the aspect the canvas had."""
        f = self._framed
        if f is None:
            return
        (start_m, goal_m, aspect, pos, look) = f
        try:
            now_aspect = float(cam.aspect)
            # the view framed last, or the one before it: a report sent before the browser applied the
            # last framing (still on its way) shows the earlier pose, and may be the only report of a new
            # canvas shape (the docked panels at 1280 x 720 once kept a view framed for the full width)
            same_view = any(np.allclose(cam.position, p, atol=1e-3 * max(1.0, np.linalg.norm(p - q)))
                            and np.allclose(cam.look_at, q, atol=1e-3 * max(1.0, np.linalg.norm(p - q)))
                            for p, q in self._recent_poses)
        except Exception:
            return
        if same_view and abs(now_aspect - aspect) > 0.03 * aspect:
            self.frame(start_m, goal_m)

    def _aspect(self) -> float:
        cam = self.client.camera
        try:
            w, h = float(cam.image_width), float(cam.image_height)
        except Exception:  # no camera message yet
            return 0.8
        return w / h if w > 0 and h > 0 else 0.8

    def _send_js(self, source: str) -> None:
        from viser import _messages

        self.client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=source))

    def set_locked(self, locked: bool, start_m=None, goal_m=None) -> None:
        """Lock the side view (framing A and B first) or free the 3D orbit."""
        self.locked = bool(locked)
        with self.client.atomic():
            if self.locked and start_m is not None:
                self._pose(start_m, goal_m)
            self._send_js(lock_js(self.locked))

    def _pose(self, start_m, goal_m) -> None:
        aspect = self._aspect()
        pos, look = frame_camera(start_m, goal_m, aspect=aspect)
        cam = self.client.camera
        cam.position = tuple(float(v) for v in pos)  # first: the position setter drags the look-at along
        cam.look_at = tuple(float(v) for v in look)
        cam.up_direction = (0.0, 0.0, 1.0)
        self._framed = (tuple(start_m), tuple(goal_m), aspect, np.asarray(pos, float), np.asarray(look, float))
        self._recent_poses = (self._recent_poses + [(self._framed[3], self._framed[4])])[-2:]

    def frame(self, start_m, goal_m) -> None:
        """Look at A and B (and the ground) from the side; keeps the lock as it is."""
        with self.client.atomic():
            self._pose(start_m, goal_m)
            if self.locked:
                self._send_js(lock_js(True))  # re-pinned to the side view's azimuth

    def shows(self, start_m, goal_m) -> bool:
        """Whether A and B are both on screen in this tab's current view (the browser's last report)."""
        cam = self.client.camera
        try:
            pos, look, up, fov = cam.position, cam.look_at, cam.up_direction, float(cam.fov)
        except Exception:
            return False
        pts = np.array([[start_m[0], 0.0, start_m[1]], [goal_m[0], 0.0, goal_m[1]]])
        return visible_in_view(pts, pos, look, up, fov, self._aspect())

    def follow(self, start_m, goal_m) -> bool:
        """Frame A and B when either has left the screen; True if it did."""
        if self.shows(start_m, goal_m):
            return False
        self.frame(start_m, goal_m)
        return True
