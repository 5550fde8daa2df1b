"""A purged plot never throws in the page: viser's plot component purges a plot the moment it unmounts.

viser draws a figure with ``Plotly.react`` (asynchronous when the figure waits for anything, such as
its fonts or a redraw for its margins) and calls ``Plotly.purge`` when the plot leaves the page (its
panel minimized, its tab closed, the plot replaced). A purge while a draw is still pending deletes the
plot's layout under the draw, which then ends in ``Cannot read properties of undefined (reading
'_redrawFromAutoMarginCount')``, an uncaught error in the page. The tab opened at 1024 x 768, whose
plot panel collapses to its rail just after the first plots went out, met it about one time in three
on a loaded machine (the flaky ``tests/browser/test_pilot_view.py``).

:data:`PLOTLY_GUARD_JS` wraps the page's ``Plotly`` as soon as viser's copy of plotly.js defines it:
``react`` remembers each plot's pending draw and ``purge`` waits for it, then purges. The plot is gone
from the page either way; only the clean-up waits. It is sent (:func:`install`) before the tab's first
plot, so plotly.js finds the hook already in place.
"""

from __future__ import annotations

from typing import Any

__all__ = ["PLOTLY_GUARD_JS", "install"]

PLOTLY_GUARD_JS = r"""
(() => {
  if (window.__robirdPlotGuard) return;
  window.__robirdPlotGuard = true;
  // plotly.js's namespace has getter-only members: wrap it instead of assigning to it
  const guard = (P) => {
    if (!P || P.__robirdGuarded || typeof P.react !== "function" || typeof P.purge !== "function") return P;
    const pending = new WeakMap();
    const react = (gd, ...args) => {
      const drawn = Promise.resolve(P.react(gd, ...args));
      const before = pending.get(gd) || Promise.resolve();
      pending.set(gd, Promise.all([before, drawn.catch(() => null)]).then(() => null, () => null));
      return drawn;
    };
    const purge = (gd) => {
      const p = gd && pending.get(gd);
      if (!p) return P.purge(gd);
      pending.delete(gd);
      p.then(() => P.purge(gd));
      return gd;
    };
    const own = {react, purge, __robirdGuarded: true};
    return new Proxy({}, {
      get: (_, k) => (k in own ? own[k] : P[k]),
      has: (_, k) => k in own || k in P,
    });
  };
  let current = guard(window.Plotly);
  try {
    Object.defineProperty(window, "Plotly", {configurable: true, enumerable: true,
      get: () => current, set: (v) => { current = guard(v); }});
  } catch (e) { /* keep the page going without the guard */ }
})();
"""


def install(client: Any) -> None:
    """Send the guard to one tab (before its first plot: messages run in order)."""
    from viser import _messages

    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=PLOTLY_GUARD_JS))
