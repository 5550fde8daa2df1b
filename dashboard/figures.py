"""Plotly figures of a plan result: pure functions ``make_*_figure(result, ...) -> go.Figure``.

They read a :class:`model.planning.planner.PlanResult` (and, for the overlay, a :class:`LogOverlay`) and draw
it; no physics is computed here. The paths themselves are drawn in the 3D scene (:mod:`dashboard.scene`).

* :func:`make_velocity_figure` -- velocity traces of the best and a chosen candidate, with a flight
  log's measured speed against its simulation (the seed's figure 4.3);
* :func:`make_energy_time_figure` -- energy against time per candidate (figure 4.4);
* :func:`make_surface_figure` -- energy over pitch x throttle with the optimum marked (figures 4.5-4.7);
* :func:`make_thrust_study_figure`, :func:`make_tornado_study_figure`, :func:`make_sensitivity_table_figure`
  -- the thrust study (figures 4.8-4.10) and the +-30 % study (Table 4.3): ``model.studies.report``'s figures
  (the CLI's ``--html`` pictures), re-stacked into one column for the narrow plot panel.

The live energy surface is drawn here as a heatmap of the current plan rather than with
``model.studies.report.make_surface_figure`` (3D surfaces of a separate ``EnergySurface`` study): it must follow
every slider move, and 3D surfaces lag far behind under rapid updates.

The live figures are built as plain plotly dicts wrapped with ``go.Figure(spec, _validate=False)``: plotly's
per-property validation costs 50-250 ms per figure, which a live view re-planning on every slider move
cannot afford. ``tests/test_dashboard_figures.py`` checks every figure against plotly's validators.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Iterable

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.colors import sequential

__all__ = [
    "ENERGY_SCALE",
    "ENERGY_CSS_GRADIENT",
    "BEST_COLOR",
    "SELECTED_COLOR",
    "LOG_COLOR",
    "POWER_LABELS",
    "LogOverlay",
    "energy_rgb",
    "make_velocity_figure",
    "make_energy_time_figure",
    "make_surface_figure",
    "make_thrust_study_figure",
    "make_tornado_study_figure",
    "tornado_groups",
    "make_sensitivity_table_figure",
    "stack_subplots",
    "empty_figure",
    "surface_energy",
]

#: Colour scale of energies (paths in the scene, surface, energy plot): low energy dark, high bright.
ENERGY_SCALE = "Viridis"
BEST_COLOR = "#ff7f0e"
#: The inspected candidate: magenta, a hue no energy colour (Viridis: purple, blue, green, yellow) has.
SELECTED_COLOR = "#e7298a"
LOG_COLOR = "#2ca02c"
POWER_LABELS = {"linear": "linear", "quadratic": "second degree", "cubic": "third degree"}
_SEED_FIG = {"linear": "4.5", "quadratic": "4.6", "cubic": "4.7"}
_STOPS = np.array([[int(h[i:i + 2], 16) for i in (1, 3, 5)] for h in sequential.Viridis], dtype=float)
#: The energy colour scale as a CSS gradient (the scene's key).
ENERGY_CSS_GRADIENT = "linear-gradient(to right, " + ", ".join(sequential.Viridis) + ")"


@dataclass
class LogOverlay:
    """One segment of a flight log and its simulation with the current coefficients (velocity plot).

    Attributes
    ----------
    name : str
        Log and segment, for the legend.
    t_s : ndarray
        Sample times from the segment start [s].
    vx_m_s, vh_m_s : ndarray
        Measured horizontal (GPS) and vertical ground velocity [m/s].
    vx_sim_m_s, vh_sim_m_s : ndarray
        The model flown from the segment's own initial condition (``model.logs.identify.simulate_segment``).
    mae_vx_m_s, mae_vh_m_s : float
        Mean absolute errors (eq 3.7, ``model.logs.identify.evaluate``) over the log's segments of this mode [m/s].
    mode : str
        'glide' or 'climb'.
    mae_airspeed_m_s : float
        For a log with an airspeed sensor, which ``evaluate`` compares against airspeed instead of vx [m/s].
    """

    name: str
    t_s: np.ndarray
    vx_m_s: np.ndarray
    vh_m_s: np.ndarray
    vx_sim_m_s: np.ndarray
    vh_sim_m_s: np.ndarray
    mae_vx_m_s: float = math.nan
    mae_vh_m_s: float = math.nan
    mode: str = ""
    mae_airspeed_m_s: float = math.nan

    @property
    def mae_text(self) -> str:
        if not (np.isfinite(self.mae_vx_m_s) or np.isfinite(self.mae_vh_m_s) or np.isfinite(self.mae_airspeed_m_s)):
            return ""
        if not np.isfinite(self.mae_vx_m_s) and np.isfinite(self.mae_airspeed_m_s):
            return f"MAE airspeed {self.mae_airspeed_m_s:.3f} m/s (the log's sensor), vh {self.mae_vh_m_s:.3f} m/s"
        return f"MAE vx {self.mae_vx_m_s:.3f} m/s, vh {self.mae_vh_m_s:.3f} m/s"


# --------------------------------------------------------------------------------------------------
# helpers


@lru_cache(maxsize=1)
def _template() -> dict:
    lay = pio.templates["plotly_white"].to_plotly_json()["layout"]
    keep = ("font", "paper_bgcolor", "plot_bgcolor", "colorway", "hovermode", "hoverlabel", "xaxis", "yaxis", "title")
    return {"layout": {k: lay[k] for k in keep if k in lay}}


def _figure(data: list[dict], title: str, height: int = 300, **layout: Any) -> go.Figure:
    lay = {
        "template": _template(),
        "title": {"text": title, "font": {"size": 13}, "x": 0.02, "xanchor": "left"},
        "height": height,
        # Fixed margins: plotly's auto-margin pass redraws the plot from a timer, and a plot that the
        # dock hid or replaced in the meantime threw "reading '_redrawFromAutoMarginCount'" in the page.
        "margin": {"l": 52, "r": 15, "t": 46, "b": 40, "autoexpand": False},
        "legend": {"font": {"size": 10}, "orientation": "h", "yanchor": "top", "y": -0.2, "x": 0},
        "font": {"size": 11},
        "modebar": {"orientation": "v", "bgcolor": "rgba(255,255,255,0.7)"},  # not over the title
        "uirevision": "keep",  # the browser keeps the user's zoom across updates
    }
    for k, v in layout.items():
        if isinstance(v, dict) and isinstance(lay.get(k), dict):
            lay[k] = {**lay[k], **v}
        else:
            lay[k] = v
    return go.Figure({"data": data, "layout": lay}, _validate=False)


def _axis(title: str, **kw: Any) -> dict:
    return {"title": {"text": title}, **kw}


def _f(a) -> np.ndarray:
    """Values as float32 (sent to the browser as compact typed arrays); NaN is a gap."""
    return np.asarray(a, dtype=np.float32)


def energy_rgb(values: np.ndarray, lo: float | None = None, hi: float | None = None) -> np.ndarray:
    """RGB (N, 3) uint8 of values on :data:`ENERGY_SCALE` between ``lo`` and ``hi`` (default: their range)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return np.zeros((0, 3), np.uint8)
    finite = v[np.isfinite(v)]
    if lo is None:
        lo = float(np.min(finite)) if finite.size else 0.0
    if hi is None:
        hi = float(np.max(finite)) if finite.size else 1.0
    with np.errstate(invalid="ignore"):
        f = np.clip((v - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(v)
    f = np.where(np.isfinite(f), f, 0.0)
    pos = np.linspace(0.0, 1.0, _STOPS.shape[0])
    return np.stack([np.interp(f, pos, _STOPS[:, k]) for k in range(3)], axis=-1).round().astype(np.uint8)


def _rgb(c: np.ndarray) -> str:
    return f"rgb({int(c[0])},{int(c[1])},{int(c[2])})"


def _decimate(n: int, k: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(n, k)).round().astype(int)) if n else np.zeros(0, int)


def _gapped(lines: Iterable[tuple[np.ndarray, np.ndarray]]) -> tuple[list, list]:
    """One trace's x and y for many lines, separated by None gaps (much lighter than a trace each)."""
    xs, ys = [], []
    gap = np.full(1, np.nan)
    for x, y in lines:
        xs += [np.asarray(x, float), gap]
        ys += [np.asarray(y, float), gap]
    if not xs:
        return _f([]), _f([])
    return _f(np.concatenate(xs)), _f(np.concatenate(ys))


def _label(c) -> str:
    return f"pitch {c.pitch_rad:+.3f} rad, throttle {c.thrust:.2f}"


def _shown(result, selected):
    """(candidate, colour, role) of the best and, when different and sampled, the chosen candidate."""
    out = []
    if result is not None and result.best is not None and result.best.trajectory is not None:
        out.append((result.best, BEST_COLOR, "best"))
    if selected is not None and selected.trajectory is not None and (result is None or selected is not result.best):
        out.append((selected, SELECTED_COLOR, "chosen"))
    return out


# --------------------------------------------------------------------------------------------------
# figure 4.3: velocities


def make_velocity_figure(result, selected=None, overlay: LogOverlay | None = None, max_points: int = 30) -> go.Figure:
    """Horizontal (solid) and vertical (dotted) ground velocity of the best and a chosen candidate (fig 4.3).

    Every feasible candidate's horizontal velocity is drawn faintly behind, switch times are black
    crosses, the airframe's top speed a dashed line; a flight-log overlay adds a segment's measured
    velocities and their simulation from the segment's own initial condition, with the MAE.
    """
    data: list[dict] = []
    shapes: list[dict] = []
    annotations: list[dict] = []
    if result is not None:
        others = [c for c in result.candidates if c.ok and c.trajectory is not None and c is not result.best]
        if others:
            xs, ys = _gapped((c.trajectory.t_s[i], c.trajectory.vx_m_s[i]) for c in others
                             for i in [_decimate(c.trajectory.t_s.size, max_points)])
            data.append({"type": "scatter", "x": xs, "y": ys, "mode": "lines", "hoverinfo": "skip",
                         "line": {"color": "rgba(120,120,120,0.2)", "width": 1}, "name": "other candidates, vx"})
        for cand, color, who in _shown(result, selected):
            tr = cand.trajectory
            data.append({"type": "scatter", "x": _f(tr.t_s), "y": _f(tr.vx_m_s), "mode": "lines",
                         "line": {"color": color, "width": 2.5}, "name": f"{who} vx ({_label(cand)})"})
            data.append({"type": "scatter", "x": _f(tr.t_s), "y": _f(tr.vh_m_s), "mode": "lines",
                         "line": {"color": color, "width": 1.5, "dash": "dot"}, "name": f"{who} vh"})
            s = tr.switch_index - 1
            if 0 <= s < tr.t_s.size - 1:
                data.append({"type": "scatter", "x": [float(tr.t_s[s])], "y": [float(tr.vx_m_s[s])], "mode": "markers",
                             "marker": {"symbol": "x", "color": "black", "size": 9}, "showlegend": False,
                             "name": f"{who} switch", "hovertemplate": "switch at %{x:.2f} s<extra></extra>"})
        top = float(result.params.limits.top_speed_m_s)
        shapes.append({"type": "line", "xref": "paper", "x0": 0, "x1": 1, "yref": "y", "y0": top, "y1": top,
                       "line": {"color": "#d62728", "width": 1, "dash": "dash"}})
        annotations.append({"xref": "paper", "x": 0.01, "yref": "y", "y": top, "yanchor": "bottom", "xanchor": "left",
                            "text": f"top speed {top:.1f} m/s (airspeed)", "showarrow": False,
                            "font": {"size": 10, "color": "#d62728"}})
    title = "Velocity (fig 4.3)"
    if overlay is not None:
        t = _f(overlay.t_s)
        data.append({"type": "scatter", "x": t, "y": _f(overlay.vx_m_s), "mode": "markers",
                     "marker": {"color": LOG_COLOR, "size": 4}, "name": f"log {overlay.name}: measured vx"})
        data.append({"type": "scatter", "x": t, "y": _f(overlay.vh_m_s), "mode": "markers",
                     "marker": {"color": LOG_COLOR, "size": 4, "symbol": "circle-open"}, "name": "log: measured vh"})
        data.append({"type": "scatter", "x": t, "y": _f(overlay.vx_sim_m_s), "mode": "lines",
                     "line": {"color": "#145214", "width": 2}, "name": "log: simulated vx (current coefficients)"})
        data.append({"type": "scatter", "x": t, "y": _f(overlay.vh_sim_m_s), "mode": "lines",
                     "line": {"color": "#145214", "width": 1.5, "dash": "dot"}, "name": "log: simulated vh"})
        if overlay.mae_text:
            title += f"<br><span style='font-size:10px'>log {overlay.mae_text}</span>"
    # fixed margins (see _figure): room below for the legend, above for a second title line
    return _figure(data, title, height=480, shapes=shapes, annotations=annotations,
                   margin={"t": 62, "b": 200}, legend={"y": -0.2},
                   xaxis=_axis("time [s]"), yaxis=_axis("velocity [m/s]"))


# --------------------------------------------------------------------------------------------------
# figure 4.4: energy against time


def make_energy_time_figure(result, selected=None, max_points: int = 30) -> go.Figure:
    """Energy spent against time for every feasible candidate, one colour per throttle (fig 4.4).

    Candidates of one throttle share a slope (power depends on throttle alone); the best and the
    chosen candidate are drawn thick.
    """
    data: list[dict] = []
    ok = [] if result is None else [c for c in result.candidates if c.ok and c.trajectory is not None]
    if ok:
        thrusts = sorted({round(c.thrust, 6) for c in ok})
        lo, hi = min(thrusts), max(thrusts)
        cols = energy_rgb(np.array(thrusts), lo, hi if hi > lo else lo + 1.0)
        for thr, col in zip(thrusts, cols):
            group = [c for c in ok if round(c.thrust, 6) == thr]
            xs, ys = _gapped((c.trajectory.t_s[i], c.trajectory.energy_J[i]) for c in group
                             for i in [_decimate(c.trajectory.t_s.size, max_points)])
            data.append({"type": "scatter", "x": xs, "y": ys, "mode": "lines", "showlegend": False,
                         "line": {"color": _rgb(col), "width": 1}, "name": f"throttle {thr:.2f}",
                         "hovertemplate": f"throttle {thr:.2f}<br>%{{x:.2f}} s, %{{y:.0f}} J<extra></extra>"})
        data.append({"type": "scatter", "x": [None], "y": [None], "mode": "markers", "showlegend": False,
                     "hoverinfo": "skip",
                     "marker": {"colorscale": ENERGY_SCALE, "cmin": lo, "cmax": hi if hi > lo else lo + 1.0, "color": [lo],
                                "showscale": True,
                                "colorbar": {"title": {"text": "throttle", "side": "right"}, "thickness": 10, "len": 0.8}}})
        for cand, color, who in _shown(result, selected):
            tr = cand.trajectory
            data.append({"type": "scatter", "x": _f(tr.t_s), "y": _f(tr.energy_J), "mode": "lines",
                         "line": {"color": color, "width": 3}, "name": f"{who}: {cand.energy_J:.1f} J ({_label(cand)})"})
    power = "linear" if result is None else result.scenario.power
    return _figure(data, f"Energy against time, {POWER_LABELS.get(power, power)} power (fig 4.4)", height=400,
                   margin={"r": 62, "b": 100}, legend={"y": -0.25},
                   xaxis=_axis("time [s]"), yaxis=_axis("energy [J]"))


# --------------------------------------------------------------------------------------------------
# figures 4.5-4.7: energy surface


def surface_energy(result, power: str | None = None) -> np.ndarray:
    """Energy [J] over (pitch, throttle) for power model ``power`` (default: the plan's).

    A candidate's switch time does not depend on the power model, so one plan gives the surface of
    every model: the model's P(throttle) (:mod:`model.flight.power`) times the plan's switch-time grid.
    """
    if power is None or power == result.scenario.power:
        return result.energy_grid()
    from model.flight.power import make_power_model

    pm = make_power_model(power, cubic_a2_W=result.scenario.cubic_a2_W)
    return result.switch_time_grid() * pm.power_W(result.scenario.grid.thrusts())[None, :]


def make_surface_figure(result, power: str | None = None, selected=None) -> go.Figure:
    """Energy over pitch x throttle (heatmap and contours) with the grid optimum (x) and the refined one (star)."""
    data: list[dict] = []
    note = ""
    power = power or (result.scenario.power if result is not None else "linear")
    if result is not None and result.kind == "climb-glide" and result.candidates:
        g = result.scenario.grid
        e = surface_energy(result, power)
        thr, pit = _f(g.thrusts()), _f(g.pitches())
        z = _f(e)
        data.append({"type": "heatmap", "x": thr, "y": pit, "z": z, "colorscale": ENERGY_SCALE, "hoverongaps": False,
                     "showlegend": False, "name": "energy",
                     "colorbar": {"title": {"text": "energy [J]", "side": "right"}, "thickness": 10},
                     "hovertemplate": "throttle %{x:.3f}<br>pitch %{y:.3f} rad<br>%{z:.1f} J<extra></extra>"})
        status = result.status_grid()
        bad = ~np.isfinite(e)
        if bad.any():
            # infeasible candidates drawn grey, with why, instead of blank white
            why = np.where(bad, status, "").astype(str)
            data.append({"type": "heatmap", "x": thr, "y": pit, "z": _f(np.where(bad, 1.0, np.nan)), "showscale": False,
                         "colorscale": [[0, "#d9d9d9"], [1, "#d9d9d9"]], "hoverongaps": False, "showlegend": False,
                         "name": "infeasible", "text": why.tolist(),
                         "hovertemplate": "throttle %{x:.3f}<br>pitch %{y:.3f} rad<br>infeasible: %{text}<extra></extra>"})
            counts: dict[str, int] = {}
            for k in status[bad].ravel():
                counts[str(k)] = counts.get(str(k), 0) + 1
            note = "grey: no feasible path<br>(" + ", ".join(f"{n} {k}" for k, n in counts.items()) + ")"
        if np.isfinite(e).sum() >= 4 and min(e.shape) >= 2:
            data.append({"type": "contour", "x": thr, "y": pit, "z": z, "showscale": False, "hoverinfo": "skip",
                         "showlegend": False,
                         "contours": {"coloring": "none"}, "ncontours": 12,
                         "line": {"color": "rgba(255,255,255,0.55)", "width": 1}})
        if np.isfinite(e).any():
            i, j = np.unravel_index(np.nanargmin(e), e.shape)
            data.append({"type": "scatter", "x": [float(thr[j])], "y": [float(pit[i])], "mode": "markers",
                         "name": f"grid optimum {e[i, j]:.1f} J",
                         "marker": {"symbol": "x", "size": 12, "color": "white", "line": {"color": "black", "width": 1.5}}})
        ref = result.refined.candidate if result.refined is not None else None
        if ref is not None and ref.ok and power == result.scenario.power:
            data.append({"type": "scatter", "x": [ref.thrust], "y": [ref.pitch_rad], "mode": "markers",
                         "name": f"refined optimum {ref.energy_J:.1f} J",
                         "marker": {"symbol": "star", "size": 14, "color": BEST_COLOR, "line": {"color": "black", "width": 1}}})
        if selected is not None:
            data.append({"type": "scatter", "x": [selected.thrust], "y": [selected.pitch_rad], "mode": "markers",
                         "name": "chosen", "marker": {"symbol": "circle-open", "size": 13, "color": SELECTED_COLOR,
                                                      "line": {"width": 2.5}}})
    annotations = []
    if note:
        annotations.append({"text": note, "xref": "paper", "yref": "paper", "x": 0, "y": -0.17, "xanchor": "left",
                            "yanchor": "top", "showarrow": False, "align": "left", "font": {"size": 10, "color": "#666"}})
    return _figure(data, f"Energy surface, {POWER_LABELS.get(power, power)} power (fig {_SEED_FIG.get(power, '4.5')})",
                   height=440, xaxis=_axis("throttle [-]"), yaxis=_axis("pitch [rad]"), annotations=annotations,
                   margin={"r": 70, "b": 160}, legend={"y": -0.36})


# --------------------------------------------------------------------------------------------------
# study figures from model/report.py (the same pictures as the CLI's --html), laid out for the panel


def stack_subplots(fig: go.Figure, gap: float = 0.09) -> go.Figure:
    """Re-arrange a one-row figure of N subplots (``make_subplots(rows=1, cols=N)``) into one column.

    The report's figures are laid out for a wide page; the dashboard's plot panel is narrow. Only the
    axis domains and the subplot titles move; the traces are untouched.
    """
    lay = fig.layout
    xs = sorted((k for k in lay if k.startswith("xaxis")), key=lambda k: int(k[5:] or 1))
    n = len(xs)
    if n < 2:
        return fig
    titles = [a for a in (lay.annotations or []) if a.xref == "paper" and a.yref == "paper" and a.y == 1.0]
    h = (1.0 - gap * (n - 1)) / n
    for i, xk in enumerate(xs):
        yk = "yaxis" + xk[5:]
        top = 1.0 - i * (h + gap)
        lay[xk].domain = [0.0, 1.0]
        if i < n - 1 and lay[xk].title is not None:
            lay[xk].title.text = None  # one x-axis title, under the bottom panel
        if yk in lay:
            lay[yk].domain = [max(top - h, 0.0), top]
        if i < len(titles):
            titles[i].update(x=0.5, y=top, yanchor="bottom")
    fig.update_layout(height=max(int(lay.height or 450), 260 * n), margin=dict(l=55, r=15, t=70, b=40),
                      legend=dict(orientation="h", y=-0.08, yanchor="top", x=0, font=dict(size=10)))
    fig.update_annotations(font_size=11)
    return fig


def make_thrust_study_figure(study) -> go.Figure:
    """The thrust study (figures 4.8-4.10) of :func:`model.studies.thrust.thrust_study`: ``model.studies.report``'s figure, stacked."""
    from model.studies import report

    fig = stack_subplots(report.make_thrust_figure(study))
    fig.update_layout(title=dict(text="Thrust study (figs 4.8-4.10)", font=dict(size=13)))
    return fig


def tornado_groups(study, tol_pct: float = 0.05) -> list[tuple[list[str], list]]:
    """The study's tornado bars grouped by power model, power models whose bars agree (every change
    within ``tol_pct`` percentage points) sharing one group: [(powers, bars of the first), ...]."""
    by_power: dict[str, list] = {}
    for b in study.bars:
        by_power.setdefault(b.power, []).append(b)

    def key(bars):
        def r(v):
            return None if v is None or not math.isfinite(v) else round(v / tol_pct)
        return sorted((b.mode, b.coefficient, r(b.low_energy_change_pct), r(b.high_energy_change_pct)) for b in bars)

    groups: list[tuple[list[str], list, list]] = []
    for power, bars in by_power.items():
        k = key(bars)
        for g in groups:
            if g[2] == k:
                g[0].append(power)
                break
        else:
            groups.append(([power], bars, k))
    return [(powers, bars) for powers, bars, _ in groups]


def make_tornado_study_figure(study) -> go.Figure:
    """The tornado of :func:`model.studies` ``sensitivity_study``: optimal-energy change per coefficient
    change, largest swing on top, one panel per power model only where the power models differ."""
    from plotly.subplots import make_subplots

    from model.studies import report

    groups = tornado_groups(study)
    if len(groups) == 1 and len(groups[0][0]) > 1:
        titles = ["every power model (" + ", ".join(groups[0][0]) + "): the same changes"]
    else:
        titles = [", ".join(p) + " power" for p, _ in groups]
    n = max(len(groups), 1)
    fig = make_subplots(rows=n, cols=1, subplot_titles=titles or None, vertical_spacing=0.16 if n > 1 else 0.1)
    for i, (_, bars) in enumerate(groups):
        report.add_tornado_bars(fig, bars, row=i + 1, col=1, legend=i == 0)
    fig.update_xaxes(title_text="optimal energy vs baseline [%]", row=n, col=1)
    per = max((len(b) for _, b in groups), default=1)
    fig.update_layout(barmode="overlay", height=max(260, 110 + n * (70 + 26 * per)),
                      title=dict(text="Optimal energy change per coefficient change", font=dict(size=13)),
                      margin=dict(l=80, r=15, t=70, b=80, autoexpand=False), font=dict(size=11),
                      legend=dict(orientation="h", y=-0.12 if n > 1 else -0.25, yanchor="top", x=0, font=dict(size=10)))
    fig.update_annotations(font_size=11)
    return fig


def make_sensitivity_table_figure(study) -> go.Figure:
    """Table 4.3 of :func:`model.studies.sensitivity.sensitivity_study` (``model.studies.report``'s table)."""
    from model.studies import report

    fig = report.make_sensitivity_table_figure(study)
    fig.update_layout(title=dict(font=dict(size=12)))
    return fig


def empty_figure(title: str, note: str = "", height: int = 300) -> go.Figure:
    """A placeholder with a note, before the first result."""
    ann = [{"text": note, "xref": "paper", "yref": "paper", "x": 0.5, "y": 0.5, "showarrow": False,
            "font": {"size": 12, "color": "#666"}}] if note else []
    return _figure([], title, height=height, annotations=ann, xaxis={"visible": False}, yaxis={"visible": False})
