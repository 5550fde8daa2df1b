"""A planned leg on the map: a plotly ``scattermap`` figure, for the dashboard and for HTML reports.

The figure draws the track (the flown path's ground trace), A (home), the switch point and B on an
OpenStreetMap style. The tiles load where the browser reaches the internet; the track and the points
are data in the figure and draw without it. Hover texts give the altitude above home and AMSL.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go

from model.planning.geo import GeoLeg
from model.planning.result import PlanResult

__all__ = ["MAP_STYLE", "make_leg_map_figure"]

#: The map style: OpenStreetMap's raster tiles, which need no access token.
MAP_STYLE = "open-street-map"

_CLIMB, _GLIDE, _POINT = "#d62728", "#1f77b4", "#222222"


def _zoom(span_deg: float) -> float:
    # web-mercator zoom whose 512 px tile spans about twice the leg
    return float(np.clip(math.log2(360.0 / max(2.0 * span_deg, 1e-6)), 1.0, 18.0))


def make_leg_map_figure(leg: GeoLeg, result: PlanResult | None = None, title: str | None = None) -> go.Figure:
    """The leg on a map: the straight track A -> B, and the planned climb and glide when ``result`` is given.

    Parameters
    ----------
    leg : GeoLeg
    result : PlanResult, optional
        A plan of ``leg.scenario(...)``; its flown candidate (refined when there is one) is drawn,
        the climb and the glide in two colours, with the switch point.
    title : str, optional
    """
    fig = go.Figure()
    lat_ab, lon_ab = leg.locate(np.linspace(0.0, leg.distance_m, 33))
    fig.add_trace(go.Scattermap(lat=lat_ab, lon=lon_ab, mode="lines", name="track A-B",
                                line=dict(width=2, color="#7f7f7f"), hoverinfo="skip"))
    cand = None if result is None else result.flown
    tr = None if cand is None else cand.trajectory
    points = [("A (home)", 0.0, leg.start_alt_m)]
    if tr is not None:
        k = tr.switch_index
        lat, lon, alt = leg.locate(tr.x_m, tr.h_m)
        hover = [f"{a:.1f} m above home ({a + leg.home_alt_amsl_m:.1f} m AMSL), {x:.0f} m along"
                 for a, x in zip(alt, tr.x_m)]
        if k > 0:
            fig.add_trace(go.Scattermap(lat=lat[:k], lon=lon[:k], mode="lines", name="climb",
                                        line=dict(width=4, color=_CLIMB), text=hover[:k], hoverinfo="text"))
            points.append(("switch to glide", float(tr.x_m[k - 1]), float(tr.h_m[k - 1])))
        fig.add_trace(go.Scattermap(lat=lat[max(k - 1, 0):], lon=lon[max(k - 1, 0):], mode="lines", name="glide",
                                    line=dict(width=4, color=_GLIDE), text=hover[max(k - 1, 0):], hoverinfo="text"))
    points.append(("B", leg.distance_m, leg.goal_alt_m))
    x = np.array([p[1] for p in points])
    plat, plon = leg.locate(x)
    fig.add_trace(go.Scattermap(
        lat=plat, lon=plon, mode="markers+text", name="points", marker=dict(size=11, color=_POINT),
        text=[p[0] for p in points], textposition="top right",
        hovertext=[f"{p[0]}: {p[2]:.1f} m above home ({p[2] + leg.home_alt_amsl_m:.1f} m AMSL)" for p in points],
        hoverinfo="text"))
    span = max(abs(leg.goal_lat_deg - leg.home_lat_deg),
               abs(leg.goal_lon_deg - leg.home_lon_deg) * math.cos(math.radians(leg.home_lat_deg)))
    fig.update_layout(
        map=dict(style=MAP_STYLE, zoom=_zoom(span),
                 center=dict(lat=0.5 * (leg.home_lat_deg + leg.goal_lat_deg),
                             lon=0.5 * (leg.home_lon_deg + leg.goal_lon_deg))),
        title=title or f"{leg.distance_m:.0f} m at {leg.bearing_deg:.1f} deg",
        margin=dict(l=0, r=0, t=40, b=0), legend=dict(x=0.01, y=0.99),
    )
    return fig
