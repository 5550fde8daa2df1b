"""Plotly figures of the studies and self-contained HTML pages: the report rendering used by the CLI's
``--html`` and reused by the dashboard, so both show the same pictures.

Every ``make_*_figure`` is a pure function of a study result (:mod:`model.studies.surface`, ``thrust``,
``sensitivity``, ``monte_carlo_study``, ``mission``) returning a ``plotly.graph_objects.Figure``;
:func:`write_html` puts figures in one page that embeds plotly.js, so the file opens offline and can be
mailed. Pitch stays in radians, as in the seed's figures.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from model.studies.mission import MissionSummary
from model.studies.monte_carlo_study import MonteCarloStudy
from model.studies.reach import ReachMap
from model.studies.sensitivity import SensitivityStudy
from model.studies.surface import EnergySurface
from model.studies.thrust import ThrustStudy

__all__ = [
    "POWER_COLOURS",
    "make_surface_figure",
    "make_thrust_figure",
    "make_shortcut_table_figure",
    "make_sensitivity_table_figure",
    "make_tornado_figure",
    "add_tornado_bars",
    "make_monte_carlo_figure",
    "make_mission_figure",
    "make_reach_figure",
    "figures_for",
    "html_page",
    "write_html",
]

#: One colour per power model, the same in every figure.
POWER_COLOURS = {"linear": "#1f77b4", "quadratic": "#2ca02c", "cubic": "#d62728"}


def _colour(power: str) -> str:
    return POWER_COLOURS.get(power, "#7f7f7f")


def _f(v: Any, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt)


def _scenario_title(s) -> str:
    g = s.grid
    return (f"A=({s.start_m[0]:g}, {s.start_m[1]:g}) m to B=({s.goal_m[0]:g}, {s.goal_m[1]:g}) m, "
            f"{s.airspeed_m_s:g} m/s, {g.n_pitch}x{g.n_thrust} grid")


# --------------------------------------------------------------------------------------------------
# surface (figures 4.5-4.7)


def make_surface_figure(surface: EnergySurface) -> go.Figure:
    """Energy over (throttle, pitch), one 3D surface per power model with its optimum marked."""
    k = len(surface.powers)
    fig = make_subplots(rows=1, cols=k, specs=[[{"type": "scene"}] * k],
                        subplot_titles=[f"{p} power" for p in surface.powers], horizontal_spacing=0.02)
    for i, p in enumerate(surface.powers):
        e = surface.energy(p)
        # one colour axis for every panel: the same colour is the same energy, read off one colour bar
        fig.add_trace(go.Surface(x=surface.thrusts, y=surface.pitches_rad, z=e, coloraxis="coloraxis",
                                 name=p, hovertemplate="throttle %{x:.3f}<br>pitch %{y:.3f} rad<br>%{z:.1f} J<extra></extra>"),
                      row=1, col=i + 1)
        for opt, symbol, label in ((surface.optimum.get(p), "diamond", "grid optimum"),
                                   (surface.refined.get(p), "cross", "refined optimum")):
            if opt is None:
                continue
            fig.add_trace(go.Scatter3d(x=[opt.thrust], y=[opt.pitch_rad], z=[opt.energy_J], mode="markers",
                                       marker=dict(size=11, color=_colour(p), symbol=symbol,
                                                   line=dict(color="black", width=2)), name=f"{p} {label}",
                                       hovertemplate=(f"{label}<br>throttle {opt.thrust:.3f}<br>pitch {opt.pitch_rad:.4f} rad"
                                                      f"<br>{opt.energy_J:.1f} J<extra></extra>")),
                          row=1, col=i + 1)
        scene = "scene" if i == 0 else f"scene{i + 1}"
        # the camera a little farther out: the default one cut the surfaces' near corner and the z ticks
        fig.layout[scene].update(xaxis_title="throttle [-]", yaxis_title="pitch [rad]", zaxis_title="energy [J]",
                                 camera=dict(eye=dict(x=1.7, y=1.7, z=1.1)))
    fig.update_layout(title=f"Climb energy over pitch and throttle ({_scenario_title(surface.scenario)})",
                      height=640, margin=dict(l=20, r=20, t=90, b=30), showlegend=False,
                      coloraxis=dict(colorscale="Viridis", colorbar=dict(title=dict(text="energy [J]"), len=0.75)))
    return fig


# --------------------------------------------------------------------------------------------------
# thrust study (figures 4.8-4.10)


def make_thrust_figure(study: ThrustStudy) -> go.Figure:
    """Shortest-climb pitch, its climb time, and energy per throttle for every power model."""
    fig = make_subplots(rows=1, cols=3, subplot_titles=(
        "pitch of the shortest climb (fig. 4.8)", "shortest climb time (fig. 4.9)", "energy per throttle (fig. 4.10)"))
    fig.add_trace(go.Scatter(x=study.thrusts, y=study.best_pitch_rad, mode="lines+markers", name="shortest-climb pitch",
                             line=dict(color="#444")), row=1, col=1)
    fig.add_trace(go.Scatter(x=study.thrusts, y=study.min_switch_time_s, mode="lines+markers", name="shortest climb",
                             line=dict(color="#444")), row=1, col=2)
    for i, p in enumerate(study.powers):
        c = _colour(p)
        fig.add_trace(go.Scatter(x=study.fine_thrusts, y=study.fine_energy_J[i], mode="lines", line=dict(color=c),
                                 name=f"{p}: power x shortest climb", legendgroup=p), row=1, col=3)
        fig.add_trace(go.Scatter(x=study.thrusts, y=study.energy_J[i], mode="markers", marker=dict(color=c, size=6),
                                 name=f"{p}: grid", legendgroup=p, showlegend=False), row=1, col=3)
        opt = study.plan_optimum.get(p)
        if opt is not None:
            fig.add_trace(go.Scatter(x=[opt.thrust], y=[opt.energy_J], mode="markers",
                                     marker=dict(color=c, size=13, symbol="star", line=dict(color="black", width=1)),
                                     name=f"{p}: plan optimum ({opt.source})", legendgroup=p,
                                     hovertemplate=(f"plan optimum<br>throttle {opt.thrust:.3f}<br>pitch {opt.pitch_rad:.4f} rad"
                                                    f"<br>{opt.energy_J:.1f} J<extra></extra>")), row=1, col=3)
    for col in (1, 2, 3):
        fig.update_xaxes(title_text="throttle [-]", row=1, col=col)
    fig.update_yaxes(title_text="pitch [rad]", row=1, col=1)
    fig.update_yaxes(title_text="climb time [s]", row=1, col=2)
    fig.update_yaxes(title_text="energy [J]", row=1, col=3)
    fig.update_layout(title=f"Thrust study ({_scenario_title(study.scenario)})", height=460,
                      legend=dict(orientation="h", y=-0.2))
    return fig


def make_shortcut_table_figure(study: ThrustStudy) -> go.Figure:
    """The seed's shortcut (power x shortest-climb time) against the full plan, per power model."""
    rows = study.comparison()
    head = ["power", "shortcut throttle", "shortcut pitch [rad]", "shortcut energy [J]", "plan throttle",
            "plan pitch [rad]", "plan energy [J]", "difference [J]", "difference [%]"]
    cols = [[r["power"] for r in rows],
            [_f(r["shortcut_thrust"], ".3f") for r in rows], [_f(r["shortcut_pitch_rad"], ".4f") for r in rows],
            [_f(r["shortcut_energy_J"], ".1f") for r in rows], [_f(r["plan_thrust"], ".3f") for r in rows],
            [_f(r["plan_pitch_rad"], ".4f") for r in rows], [_f(r["plan_energy_J"], ".1f") for r in rows],
            [_f(r["difference_J"], "+.2f") for r in rows], [_f(r["difference_pct"], "+.2f") for r in rows]]
    fig = go.Figure(go.Table(header=dict(values=head, fill_color="#e8e8e8"), cells=dict(values=cols)))
    fig.update_layout(title="Shortcut against the full plan (shortcut minus plan)", height=120 + 40 * len(rows),
                      margin=dict(l=10, r=10, t=50, b=10))
    return fig


# --------------------------------------------------------------------------------------------------
# sensitivity (Table 4.3) and tornado


def _row_label(r) -> str:
    return "baseline" if r.mode is None else f"{r.mode} {r.coefficient} {r.change_pct:+g} %"


def make_sensitivity_table_figure(study: SensitivityStudy) -> go.Figure:
    """Table 4.3: optimal throttle, pitch and energy per coefficient change and power model."""
    rows = study.rows
    head = ["change", "power", "throttle", "pitch [rad]", "energy [J]", "vs baseline [%]", "grid throttle",
            "grid pitch [rad]", "grid energy [J]"]
    cols = [[_row_label(r) for r in rows], [r.power for r in rows], [_f(r.thrust, ".4f") for r in rows],
            [_f(r.pitch_rad, ".4f") for r in rows], [_f(r.energy_J, ".1f") for r in rows],
            [_f(r.energy_change_pct, "+.2f") for r in rows], [_f(r.grid_thrust, ".3f") for r in rows],
            [_f(r.grid_pitch_rad, ".3f") for r in rows], [_f(r.grid_energy_J, ".1f") for r in rows]]
    fig = go.Figure(go.Table(header=dict(values=head, fill_color="#e8e8e8"), cells=dict(values=cols)))
    which = "refined optimum" if study.refine else "grid optimum"
    fig.update_layout(title=f"Sensitivity of the optimum ({which}; {_scenario_title(study.scenario)})",
                      height=min(3000, 140 + 22 * len(rows)), margin=dict(l=10, r=10, t=50, b=10))
    return fig


def add_tornado_bars(fig: go.Figure, bars: Sequence[Any], row: int, col: int, legend: bool) -> None:
    """Add one power model's tornado bars (:class:`model.studies.sensitivity.TornadoBar`) to subplot (``row``, ``col``) of ``fig``:
    the low and the high change of each coefficient overlaid, rank 1 (the largest swing) on top;
    ``legend`` shows the two sides in the legend (once per figure)."""
    bars = sorted(bars, key=lambda b: -b.rank)  # rank 1 drawn on top
    labels = [f"{b.mode} {b.coefficient}" for b in bars]
    for side, colour in (("low", "#4c78a8"), ("high", "#f58518")):
        vals = [getattr(b, f"{side}_energy_change_pct") for b in bars]
        pcts = [getattr(b, f"{side}_change_pct") for b in bars]
        fig.add_trace(go.Bar(y=labels, x=[np.nan if v is None else v for v in vals], orientation="h",
                             marker_color=colour, name=f"{side} change", showlegend=legend, legendgroup=side,
                             customdata=[np.nan if v is None else v for v in pcts],
                             hovertemplate="%{y} %{customdata:+g} %: optimal energy %{x:+.2f} %<extra></extra>"),
                      row=row, col=col)


def make_tornado_figure(study: SensitivityStudy) -> go.Figure:
    """Optimal-energy change at the lowest and highest change of each coefficient, largest swing on top."""
    powers = list(dict.fromkeys(b.power for b in study.bars))
    fig = make_subplots(rows=1, cols=max(len(powers), 1), subplot_titles=[f"{p} power" for p in powers],
                        shared_yaxes=False, horizontal_spacing=0.12)
    for i, p in enumerate(powers):
        add_tornado_bars(fig, [b for b in study.bars if b.power == p], row=1, col=i + 1, legend=i == 0)
        fig.update_xaxes(title_text="optimal energy vs baseline [%]", row=1, col=i + 1)
    fig.update_layout(barmode="overlay", title="Which coefficient moves the optimal energy most",
                      height=max(320, 120 + 28 * (len(study.bars) // max(len(powers), 1))))
    return fig


def make_monte_carlo_figure(mc: MonteCarloStudy) -> go.Figure:
    """Histogram of the optimal energy over the coefficient draws, per power model, baseline marked."""
    fig = make_subplots(rows=1, cols=len(mc.powers), subplot_titles=[f"{p} power" for p in mc.powers])
    for i, p in enumerate(mc.powers):
        e = mc.energy_J[i]
        fig.add_trace(go.Histogram(x=e[np.isfinite(e)], marker_color=_colour(p), name=p, showlegend=False),
                      row=1, col=i + 1)
        b = mc.baseline.get(p)
        if b is not None:
            fig.add_vline(x=b.energy_J, line_dash="dash", line_color="black", row=1, col=i + 1)
        fig.update_xaxes(title_text="optimal energy [J]", row=1, col=i + 1)
    fig.update_layout(title=(f"Optimal energy under {mc.n_samples} draws of the {mc.mode} set's "
                             f"{', '.join(mc.names)} (dashed: fitted values)"), height=380)
    return fig


def make_mission_figure(summary: MissionSummary) -> go.Figure:
    """The best plan's energy against the physical floor and the mechanical energy gained."""
    powers = [r.power for r in summary.rows]
    fig = go.Figure()
    fig.add_trace(go.Bar(x=powers, y=[r.energy_J for r in summary.rows], name="plan (electrical)",
                         marker_color=[_colour(p) for p in powers]))
    fig.add_trace(go.Bar(x=powers, y=[r.floor_J for r in summary.rows], name="floor m g height", marker_color="#999"))
    fig.add_trace(go.Bar(x=powers, y=[np.nan if r.mechanical_J is None else r.mechanical_J for r in summary.rows],
                         name="potential + kinetic gained", marker_color="#555"))
    fig.update_layout(barmode="group", yaxis_title="energy [J]", height=420,
                      title=(f"Mission: energy against the physical floor; battery {summary.battery_Wh:.1f} Wh "
                             f"x {summary.usable_fraction:g} usable ({_scenario_title(summary.scenario)})"))
    return fig


def _reach_hover(r: ReachMap) -> list[list[str]]:
    text = []
    for j in range(r.h_m.size):
        row = []
        for i in range(r.x_m.size):
            k = str(r.kind[j, i])
            parts = [f"B = ({r.x_m[i]:.1f}, {r.h_m[j]:.1f}) m", k]
            if math.isfinite(r.energy_J[j, i]):
                parts.append(f"{r.energy_J[j, i]:.1f} J, {100 * r.battery_share[j, i]:.2f} % of the battery")
                parts.append(f"throttle {r.thrust[j, i]:.3f}, pitch {r.pitch_rad[j, i]:+.4f} rad")
            if r.probability is not None and math.isfinite(r.probability[j, i]):
                parts.append(f"reached within the battery in {100 * r.probability[j, i]:.0f} % of {r.n_valid} draws")
            if r.error[j, i]:
                parts.append(html.escape(str(r.error[j, i])))
            row.append("<br>".join(parts))
        text.append(row)
    return text


def make_reach_figure(r: ReachMap, goal_m: tuple[float, float] | None = None) -> go.Figure:
    """Heatmap of the cheapest plan's energy over the goal cells seen from the side, A and B marked.

    Unreachable (and failed or cancelled) cells stay blank, glide-only cells are 0 J. With a Monte
    Carlo set a second heatmap shows the probability of reaching each cell within the battery.
    ``goal_m`` is the goal B to mark (default: the scenario's goal).
    """
    goal = tuple(r.scenario.goal_m) if goal_m is None else tuple(goal_m)
    mc = r.probability is not None
    fig = make_subplots(rows=2 if mc else 1, cols=1, shared_xaxes=True, vertical_spacing=0.1,
                        subplot_titles=["energy of the cheapest plan [J]"]
                        + (["probability of reaching the cell within the battery"] if mc else []))
    hover = _reach_hover(r)
    bar_y = 0.78 if mc else 0.5
    bar_len = 0.45 if mc else 1.0
    fig.add_trace(go.Heatmap(x=r.x_m, y=r.h_m, z=r.energy_J, colorscale="Viridis", hoverinfo="text", text=hover,
                             colorbar=dict(title="J", y=bar_y, len=bar_len), name="energy"), row=1, col=1)
    rows = [1, 2] if mc else [1]
    if mc:
        fig.add_trace(go.Heatmap(x=r.x_m, y=r.h_m, z=r.probability, zmin=0, zmax=1, colorscale="RdYlGn",
                                 hoverinfo="text", text=hover, colorbar=dict(title="P", y=0.22, len=0.45),
                                 name="probability"), row=2, col=1)
    (xa, ha) = r.scenario.start_m
    for row in rows:
        fig.add_trace(go.Scatter(x=[xa], y=[ha], mode="markers+text", text=["A"], textposition="top center",
                                 marker=dict(size=12, color="#1f77b4", line=dict(color="white", width=2)),
                                 name="start A", showlegend=row == 1), row=row, col=1)
        fig.add_trace(go.Scatter(x=[goal[0]], y=[goal[1]], mode="markers+text", text=["B"], textposition="top center",
                                 marker=dict(size=14, symbol="star", color="#d62728", line=dict(color="white", width=1)),
                                 name="goal B", showlegend=row == 1), row=row, col=1)
        fig.update_yaxes(title_text="altitude [m]", row=row, col=1)
    fig.update_xaxes(title_text="x [m]", row=rows[-1], col=1)
    counts = ", ".join(f"{n} {k}" for k, n in r.counts().items())
    fig.update_layout(title=f"Reach from A = ({xa:g}, {ha:g}) m, {r.scenario.airspeed_m_s:g} m/s, {r.scenario.power} power, "
                            f"battery {r.battery_Wh:.2f} Wh: {counts}",
                      height=800 if mc else 480, legend=dict(orientation="h", y=-0.12))
    return fig


# --------------------------------------------------------------------------------------------------
# pages


def figures_for(result: Any) -> list[go.Figure]:
    """The report figures of any study result."""
    if isinstance(result, EnergySurface):
        return [make_surface_figure(result)]
    if isinstance(result, ThrustStudy):
        return [make_thrust_figure(result), make_shortcut_table_figure(result)]
    if isinstance(result, SensitivityStudy):
        return [make_sensitivity_table_figure(result), make_tornado_figure(result)]
    if isinstance(result, MonteCarloStudy):
        return [make_monte_carlo_figure(result)]
    if isinstance(result, MissionSummary):
        return [make_mission_figure(result)]
    if isinstance(result, ReachMap):
        return [make_reach_figure(result)]
    raise ValueError(f"result: no report for {type(result).__name__}")


def html_page(figures: Sequence[go.Figure], title: str, notes: Sequence[str] = ()) -> str:
    """One self-contained HTML page: plotly.js is embedded once, before the first figure."""
    if not figures:
        raise ValueError("figures: nothing to write")
    parts = [fig.to_html(full_html=False, include_plotlyjs=(i == 0)) for i, fig in enumerate(figures)]
    notes_html = "".join(f"<p>{html.escape(n)}</p>\n" for n in notes)
    return (f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{html.escape(title)}</title>\n"
            "<style>body{font-family:sans-serif;margin:1.5em;} p{max-width:60em;}</style>\n</head>\n<body>\n"
            f"<h1>{html.escape(title)}</h1>\n{notes_html}" + "\n".join(parts) + "\n</body>\n</html>\n")


def write_html(path: str | Path, figures: Sequence[go.Figure], title: str, notes: Sequence[str] = ()) -> Path:
    """Write :func:`html_page` to ``path``; returns the path."""
    path = Path(path)
    path.write_text(html_page(figures, title, notes), encoding="utf-8")
    return path
