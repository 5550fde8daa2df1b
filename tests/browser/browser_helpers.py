"""Helpers for the real-browser tests: open a tab on the dashboard, find its controls and scene nodes."""

from __future__ import annotations

import os
import re
import struct
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from polling import wait_until  # noqa: F401  (the browser tests take it from here)

VIEWPORT = {"width": int(os.environ.get("VW", 1600)), "height": int(os.environ.get("VH", 1000))}
ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Tab:
    """One browser tab on the dashboard and the server-side app of that tab."""

    page: Any
    app: Any  # dashboard.app.ClientApp
    errors: list = field(default_factory=list)  # uncaught page errors ("pageerror")
    first_paths_s: float = float("nan")  # from page.goto to the first candidate paths in the page

    @property
    def session(self):
        return self.app.session

    def settle(self, timeout: float = 60.0) -> int:
        """Wait until the server drew the newest inputs and the page shows them; returns that version."""
        assert self.session.wait_idle(timeout), "the session did not settle"
        v = self.session.version
        wait_text(self.page, rf"update #{v}\b", timeout=timeout)
        return v

    def screenshot(self, path: Path) -> Path:
        self.page.screenshot(path=str(path))
        return path


def open_tab(browser, app, timeout: float = 90.0, viewport: dict | None = None, accept_downloads: bool = False,
             settle: bool = True) -> Tab:
    """A new browser context (fresh storage) on the app; waits for the first paths and, with ``settle``,
    for the plots and lists too."""
    before = set(app.clients)
    ctx = browser.new_context(viewport=viewport or VIEWPORT, accept_downloads=accept_downloads)
    page = ctx.new_page()
    errors: list = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    t0 = time.perf_counter()
    page.goto(app.url)
    page.wait_for_function("() => { const m = window.__viserMutable; const o = m && m.nodeRefFromName['/plan/lines'];"
                           " return !!o && o.visible; }", timeout=timeout * 1000, polling="raf")
    first_paths_s = time.perf_counter() - t0
    end = time.monotonic() + timeout
    new: set = set()
    while time.monotonic() < end:
        new = set(app.clients) - before
        if new:
            break
        time.sleep(0.02)
    assert new, "the page did not connect"
    tab = Tab(page=page, app=app.clients[max(new)], errors=errors, first_paths_s=first_paths_s)
    if settle:
        tab.settle(timeout)
    return tab


def reload_tab(tab: Tab, app, timeout: float = 90.0) -> Tab:
    """Reload the page: a new client (and ClientApp) on the server, the same browser storage."""
    before = set(app.clients)
    tab.page.reload()
    new = wait_until(lambda: set(app.clients) - before, timeout, "the reloaded page's client")
    t = Tab(page=tab.page, app=app.clients[max(new)], errors=tab.errors)
    t.settle(timeout)
    return t


def download(page, button: str, folder: Path) -> Path:
    """Click ``button``, wait for the download it starts and save it in ``folder`` under its own name."""
    with page.expect_download() as dl:
        page.get_by_role("button", name=button).click()
    path = folder / dl.value.suggested_filename
    dl.value.save_as(path)
    return path


def close_tab(tab: Tab) -> None:
    tab.page.context.close()


def wait_text(page, pattern: str, timeout: float = 30.0) -> None:
    """Wait until the page's text matches the regular expression ``pattern``."""
    page.wait_for_function("([p]) => new RegExp(p).test(document.body.innerText)", arg=[pattern],
                           timeout=timeout * 1000, polling="raf")


def _label(page, label: str):
    """The GUI label that starts with ``label`` ("Power model", not "Surface power model")."""
    return page.locator("label").filter(has_text=re.compile(rf"^\s*{re.escape(label)}")).first


def gui_input(page, label: str):
    """The text/number input in the row of the GUI control labelled ``label``."""
    lab = _label(page, label)
    return lab.locator("xpath=ancestor::div[contains(@class,'Flex-root')][1]").locator("input:not([type=hidden])").first


def type_value(page, label: str, text: str) -> None:
    """Type ``text`` into the input of the control labelled ``label`` and commit it with Enter.

    A fill made while the page applies a value the server has just written back (a refused value) can
    be undone by the page at once, before anything is sent: seen about once in six runs under load,
    the box then visibly shows the old value and the server never hears of the new one. Such a fill is
    made again; one the page took and the server later reverted is not (that would be a defect)."""
    box = gui_input(page, label)
    for _ in range(3):
        before = box.input_value()
        box.fill(text)
        if box.input_value() != before or before == text:
            break
        page.wait_for_timeout(200)
    box.press("Enter")


def slider_root(page, label: str):
    fid = _label(page, label).get_attribute("for")
    return page.locator(f"[id='{fid}']")


def choose(page, label: str, option: str) -> None:
    """Pick ``option`` in the dropdown labelled ``label``."""
    gui_input(page, label).click()
    page.locator("[role='option']", has_text=re.compile(rf"^{re.escape(option)}$")).first.click()


JS_SCREEN_OF_NODE = """
([name]) => {
    const m = window.__viserMutable;
    const obj = m.nodeRefFromName[name];
    if (!obj) return null;
    const v = obj.getWorldPosition(new m.camera.position.constructor());
    v.project(m.camera);
    const r = m.canvas.getBoundingClientRect();
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
}
"""


def node_on_screen(page, name: str) -> tuple[float, float]:
    xy = page.evaluate(JS_SCREEN_OF_NODE, [name])
    assert xy is not None, f"scene node {name} not found"
    return float(xy[0]), float(xy[1])


def node_visible(page, name: str) -> bool:
    return bool(page.evaluate("([n]) => { const o = window.__viserMutable.nodeRefFromName[n]; return !!o && o.visible; }",
                              [name]))


def save_current_screenshot(page, shots: Path, name: str) -> Path:
    """Save to the test's tmp dir; with ROBIRD_UPDATE_SCREENSHOT=1 also refresh assets/<name>."""
    path = shots / name
    page.screenshot(path=str(path))
    if os.environ.get("ROBIRD_UPDATE_SCREENSHOT") == "1":
        (ROOT / "assets" / name).write_bytes(path.read_bytes())
    return path


#: In-page stopwatch: the time of the last pointerdown, and for every "update #N" that appears in the
#: result panel the time it appeared, whether the candidate-paths geometry had changed by then (the
#: paths and the panel travel in one atomic batch) and the next animation frame (the paths painted).
JS_STOPWATCH = """() => {
  const geom = () => { const o = window.__viserMutable.nodeRefFromName['/plan/lines']; let g = null;
                       if (o) o.traverse(c => { if (!g && c.geometry) g = c.geometry.uuid; }); return g; };
  window.__lat = {down: null, geomDown: null, seen: {}};
  document.addEventListener('pointerdown', () => { window.__lat.down = performance.now(); window.__lat.geomDown = geom(); }, true);
  new MutationObserver(() => {
    const m = document.body.innerText.match(/update #(\\d+)/);
    if (m && !(m[1] in window.__lat.seen)) {
      const rec = {t: performance.now(), down: window.__lat.down, pathsChanged: geom() !== window.__lat.geomDown};
      window.__lat.seen[m[1]] = rec;
      requestAnimationFrame(() => { rec.frame = performance.now(); });
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}"""


def stopwatch(page, version: int, timeout: float = 30.0) -> dict:
    """The in-page record of ``update #version`` (see :data:`JS_STOPWATCH`), once its frame was painted."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        rec = page.evaluate("(n) => { const r = window.__lat.seen[n]; return r && r.frame ? r : null; }", str(version))
        if rec:
            return rec
        time.sleep(0.01)
    raise AssertionError(f"update #{version} never showed")


def decode_png(data: bytes) -> np.ndarray:
    """(H, W, C) uint8 of an 8-bit, non-interlaced RGB(A) PNG (Chromium's screenshots); for small clips."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, []
    w = h = c = 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0 and ctype in (2, 6), "8-bit RGB(A) only"
            c = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), np.uint8).reshape(h, 1 + w * c)
    out = np.zeros((h, w * c), np.int64)
    prev = np.zeros(w * c, np.int64)
    for y in range(h):
        f, line = int(raw[y, 0]), raw[y, 1:].astype(np.int64)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:
            cur = np.zeros(w * c, np.int64)
            for i in range(w * c):
                a = cur[i - c] if i >= c else 0
                b = prev[i]
                d = prev[i - c] if i >= c else 0
                if f == 1:
                    p = a
                elif f == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - d), abs(a - d), abs(a + b - 2 * d)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else d)
                cur[i] = (line[i] + p) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, c).astype(np.uint8)


def pixels_around(page, x: float, y: float, r: int = 4) -> np.ndarray:
    """RGB (N, 3) of the screen pixels within ``r`` of (x, y) (a small screenshot clip)."""
    img = decode_png(page.screenshot(clip={"x": x - r, "y": y - r, "width": 2 * r + 1, "height": 2 * r + 1}))
    return img.reshape(-1, img.shape[-1])[:, :3].astype(int)


def is_orange(px: np.ndarray) -> np.ndarray:
    """Pixels near the best path's orange (255, 127, 14), not any Viridis energy colour."""
    return (px[:, 0] > 200) & (px[:, 1] > 60) & (px[:, 1] < 190) & (px[:, 2] < 110)


JS_SEGMENT_ON_SCREEN = """([name, i]) => {
    const m = window.__viserMutable; const o = m.nodeRefFromName[name]; let g = null;
    if (!o) return null;
    o.traverse(c => { if (!g && c.geometry && c.geometry.attributes.instanceStart) g = c; });
    if (!g) return null;
    const a = g.geometry.attributes.instanceStart, b = g.geometry.attributes.instanceEnd;
    i = Math.min(i, a.count - 1);
    const V = m.camera.position.constructor;
    const v = new V(a.getX(i), a.getY(i), a.getZ(i)).lerp(new V(b.getX(i), b.getY(i), b.getZ(i)), 0.5);
    g.updateMatrixWorld(true); g.localToWorld(v); v.project(m.camera);
    const r = m.canvas.getBoundingClientRect();
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
}"""


def segment_on_screen(page, name: str, i: int) -> tuple[float, float]:
    """Screen position of the middle of segment ``i`` of a line-segments node."""
    xy = page.evaluate(JS_SEGMENT_ON_SCREEN, [name, i])
    assert xy is not None, f"no line geometry in {name}"
    return float(xy[0]), float(xy[1])


def canvas_rect(page) -> dict:
    return page.evaluate("() => { const r = window.__viserMutable.canvas.getBoundingClientRect(); "
                         "return {x: r.left, y: r.top, width: r.width, height: r.height}; }")


def on_canvas(page, xy: tuple[float, float], margin: float = 0.0) -> bool:
    r = canvas_rect(page)
    return (r["x"] + margin <= xy[0] <= r["x"] + r["width"] - margin
            and r["y"] + margin <= xy[1] <= r["y"] + r["height"] - margin)


def dismiss_all(page) -> None:
    """Close every notification (cosmetic, for screenshots and pixel samples)."""
    n = page.locator(".mantine-Notification-root")
    for i in reversed(range(n.count())):
        try:
            n.nth(i).locator("button").first.click(timeout=1000)
        except Exception:
            pass
