"""GUI folders and controls of one tab, and the plain-text (markdown and HTML) panels they show.

:class:`Panels` only builds controls and assigns their displayed values; which callback does what is
wired in :mod:`dashboard.app`. The ``format_*`` functions are pure (a frame in, text out) and tested
without a browser. Every range comes from :mod:`dashboard.limits`, the table the server checks
typed values against.

viser renders markdown with raw HTML and no sanitising, so every string that did not come from this
code (a file name, a log's or a coefficient set's name, an error message that quotes either) goes
through :func:`md_escape` (markdown) or :func:`html.escape` (HTML) first.

Units: the model is SI and radians; the GUI shows pitch in degrees *and* radians, and labels every
number with its unit.
"""

from __future__ import annotations

import html
import math
import re
from dataclasses import dataclass

from model.flight.params import COEFFICIENT_NAMES
from model.flight.power import POWER_KINDS

from dashboard.leg import ALT_REF_OPTIONS, KEEP_OPTIONS, option_label
from dashboard.figures import BEST_COLOR, ENERGY_CSS_GRADIENT, SELECTED_COLOR
from dashboard.limits import LIMITS, Limit, coefficient_label, coefficient_limit, coefficient_range

__all__ = [
    "Panels",
    "coefficient_range",
    "candidate_options",
    "md_escape",
    "format_power",
    "format_result",
    "format_badge",
    "format_findings",
    "format_mission",
    "format_warnings",
    "format_candidate",
    "format_cheapest",
    "format_live_sensitivity",
    "format_log",
    "format_legend",
    "format_study_table",
    "format_leg",
    "format_crosswind",
    "NO_CANDIDATE",
    "SEED_STEP_PCT",
]

NO_CANDIDATE = "(none: best only)"
#: The seed's one-at-a-time change (Table 4.3): the coefficient sliders mark it on both sides.
SEED_STEP_PCT = 30.0
#: What the log upload's file chooser offers: CSV and the autopilot formats ``model.logs.load_log`` reads.
UPLOAD_MIME_TYPES = "text/csv,.csv,.bin,.log,.tlog,.ulg"
_MD_SPECIAL = re.compile(r"([\\`*\[\]|])")  # links, images, code, emphasis and table cells


def md_escape(text: object, max_len: int = 300) -> str:
    """A user string safe to show in viser's markdown: HTML-escaped (viser renders raw HTML), the
    markdown that could make a link, an image, code or a table cell backslashed, one line, at most
    ``max_len`` characters."""
    s = " ".join(str(text).split())
    if len(s) > max_len:
        s = s[: max_len - 1] + "…"
    return _MD_SPECIAL.sub(r"\\\1", html.escape(s, quote=True))


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):+.2f} deg" if rad is not None and math.isfinite(rad) else "-"


def _num(v, nd: int = 3, unit: str = "") -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.{nd}f}{(' ' + unit) if unit else ''}"


_POWERS = {1: "", 2: "²", 3: "³"}


def format_power(pm) -> str:
    """``P = 126·throttle W``: a power model (:class:`model.flight.power.PowerModel`) in words a pilot
    reads as throttle, not time, with signs written out (``- 400·throttle²``, not ``+ -400 t^2``)."""
    terms = []
    for k, c in enumerate(pm.coefficients_W):
        if c == 0 and len(pm.coefficients_W) > 1:
            continue
        mag = f"{abs(c):.4g}·throttle{_POWERS.get(k + 1, f'^{k + 1}')}"
        if not terms:
            terms.append(mag if c >= 0 else f"-{mag}")
        else:
            terms.append(("- " if c < 0 else "+ ") + mag)
    return f"{pm.kind}: P = {' '.join(terms) if terms else '0'} W"


def candidate_options(result) -> tuple[list[str], dict[str, tuple[float, float]]]:
    """Dropdown labels of the feasible candidates, cheapest first, and the (pitch, throttle) of each.

    Labels name the grid node only (not its energy), so a choice survives re-planning; the energies
    are listed beside the list (:func:`format_cheapest`) and for the inspected one."""
    opts = [NO_CANDIDATE]
    where: dict[str, tuple[float, float]] = {}
    if result is None:
        return opts, where
    ok = sorted((c for c in result.candidates if c.ok), key=lambda c: c.energy_J)
    for c in ok:
        label = f"pitch {c.pitch_rad:+.3f} rad, throttle {c.thrust:.3f}"
        if label not in where:
            opts.append(label)
            where[label] = (c.pitch_rad, c.thrust)
    return opts, where


def format_result(frame) -> str:
    """The result panel: best and refined optimum, glide, candidates, plan time."""
    r = frame.result
    if r is None:
        return "*No plan yet.*" if frame.error is None else "*No plan: the inputs are invalid (see the warnings).*"
    lines = []
    b = r.best
    if b is None:
        lines.append(f"**No feasible path** ({r.kind}).")
    elif r.kind == "glide-only":
        lines.append(f"**Glide only**: pitch {_num(b.pitch_rad, 4, 'rad')} ({_deg(b.pitch_rad)}), no thrust, "
                     f"energy **0 J**, flight time {_num(b.flight_time_s, 2, 's')}")
    else:
        lines.append(f"**Best** pitch **{_num(b.pitch_rad, 4, 'rad')}** ({_deg(b.pitch_rad)}), thrust (throttle) "
                     f"**{_num(b.thrust, 3)}**, switch at **{_num(b.t_switch_s, 2, 's')}**, energy "
                     f"**{_num(b.energy_J, 1, 'J')}**, flight time {_num(b.flight_time_s, 2, 's')}")
        if r.refined is not None:
            c = r.refined.candidate
            lines.append(f"**Refined optimum** pitch {_num(c.pitch_rad, 4, 'rad')} ({_deg(c.pitch_rad)}), throttle "
                         f"{_num(c.thrust, 4)}, switch at {_num(c.t_switch_s, 2, 's')}, energy **{_num(c.energy_J, 1, 'J')}** "
                         f"(saves {_num(r.refined.saving_J, 2, 'J')}, {_num(r.refined.saving_pct, 2)} %)")
    if r.glide.exists:
        lines.append(f"Best glide: pitch {_num(r.glide.pitch_rad, 4, 'rad')} ({_deg(r.glide.pitch_rad)}), slope "
                     f"{_num(r.glide.slope, 4)} (glide ratio {r.glide.glide_ratio:.1f}); max climb slope "
                     f"{_num(r.max_climb.slope, 3)}; goal slope {_num(r.goal_slope, 3)}")
    if r.kind == "climb-glide" and r.candidates:
        counts: dict[str, int] = {}
        for c in r.candidates:
            counts[c.status] = counts.get(c.status, 0) + 1
        ok = counts.pop("ok", 0)
        rest = ", ".join(f"{n} {k}" for k, n in counts.items())
        e = [c.energy_J for c in r.candidates if c.ok]
        colours = f"; colour = energy, {min(e):.0f} J (dark) to {max(e):.0f} J (yellow)" if e else ""
        lines.append(f"Candidates: {ok} of {len(r.candidates)} feasible{(' (' + rest + ', hidden)') if rest else ''}{colours}")
    lines.append(f"Power: {format_power(r.scenario.power_model())}")
    stale = " (inputs invalid: showing the last valid plan)" if frame.error else ""
    lines.append(f"<small>update #{frame.version} · plan {r.elapsed_s * 1e3:.0f} ms{stale}</small>")
    return "\n\n".join(lines)


_BADGE = ('<div style="display:inline-block;padding:2px 9px;border-radius:10px;font-size:0.8em;font-weight:600;'
          'color:white;background:{bg}" title="{title}">{text}</div>')


def format_badge(result) -> str:
    """The physical checks' findings (``PlanResult.findings``) as a badge (HTML): 'checks passed' when
    there are none, else 'N findings' (listed by :func:`format_findings` below the result)."""
    if result is None:
        return _BADGE.format(bg="#868e96", title="no plan yet", text="no plan yet")
    findings = list(getattr(result, "findings", []) or [])
    if not findings:
        return _BADGE.format(bg="#2f9e44", title="no physical check found a problem with this set or plan",
                             text="&#10003; physical checks passed")
    n = len(findings)
    return _BADGE.format(bg="#e8590c", title=html.escape(f"{n} finding{'s' if n != 1 else ''} of the physical checks, "
                                                          "listed below the result"),
                         text=f"&#9888; {n} finding{'s' if n != 1 else ''}")


def format_findings(result, limit: int = 20) -> str:
    """Each finding's mode, message and code (HTML, escaped), under the result; empty without findings."""
    findings = list(getattr(result, "findings", []) or []) if result is not None else []
    if not findings:
        return ""
    items = "".join(
        f"<li><b>{html.escape(str(f.mode or 'plan'))}</b> {html.escape(str(f.message)[:400])} "
        f"<small style='color:#868e96'>({html.escape(str(f.code)[:60])})</small></li>" for f in findings[:limit])
    more = f"<li>... and {len(findings) - limit} more</li>" if len(findings) > limit else ""
    n = len(findings)
    return (f"<div style='font-size:0.85em'><b>{n} finding{'s' if n != 1 else ''} of the physical checks</b>"
            f"<ul style='margin:2px 0 0 0;padding-left:18px'>{items}{more}</ul></div>")


def format_mission(row, battery_Wh: float | None = None) -> str:
    """The mission summary of the plan (a :class:`model.studies` ``MissionRow``): battery share, flights
    per charge, the physical floor m g dh."""
    if row is None:
        return ""
    if row.energy_J <= 0:
        use = "no battery energy (gliding all the way)"
    else:
        use = (f"battery **{100.0 * row.battery_fraction:.2f} %** per flight"
               f"{f' of {battery_Wh:.1f} Wh' if battery_Wh else ''}, **{row.flights_per_charge:.0f}** flights per charge "
               f"({row.endurance_min:.0f} min of such flights)")
    floor = f"physical floor m g dh **{row.floor_J:.1f} J**"
    if row.floor_ratio is not None:
        floor += f" (the plan is {row.floor_ratio:.2f}x it)"
    if row.below_floor:
        floor += " **below the floor: the flight model supplies energy no real propulsion can**"
    return f"Mission ({row.source} optimum): {use}; {floor}"


def format_warnings(frame, notices=()) -> str:
    """Warnings in plain words: invalid or refused inputs, unreachable goal, top speed, stalls, log problems."""
    items = []
    if frame is not None and frame.error:
        items.append(f"**Invalid input**: {md_escape(frame.error)}")
    items += [f"**Refused**: {md_escape(n)}" for n in notices]
    r = None if frame is None else frame.result
    if r is not None:
        items += list(r.warnings)
    items += format_crosswind(getattr(frame, "crosswind", None))
    if getattr(frame, "overlay_error", None):
        items.append(f"Log overlay: {md_escape(frame.overlay_error)}")
    if not items:
        return "No warnings."
    return "\n".join(f"- {w}" for w in items)


def format_candidate(result, cand) -> str:
    if result is None or cand is None:
        return "Choose a candidate from the list, or type its pitch and throttle (the nearest grid node is shown)."
    head = f"pitch {_num(cand.pitch_rad, 4, 'rad')} ({_deg(cand.pitch_rad)}), throttle {_num(cand.thrust, 3)}: "
    if not cand.ok:
        return head + f"**{cand.status}** (not drawn)."
    d = "" if result.best is None or not result.best.ok else f" ({cand.energy_J - result.best.energy_J:+.1f} J vs best)"
    speed = "" if not cand.over_top_speed else f"; reaches {cand.max_airspeed_m_s:.1f} m/s, past the top speed"
    return (head + f"switch at {_num(cand.t_switch_s, 2, 's')}, energy **{_num(cand.energy_J, 1, 'J')}**{d}, "
            f"flight {_num(cand.flight_time_s, 2, 's')}, arrives {_num(cand.arrival_gap_m, 3, 'm')} above B{speed}")


def format_cheapest(result, n: int = 8) -> str:
    """The ``n`` cheapest feasible candidates with their energies (the list's labels carry none)."""
    if result is None:
        return ""
    ok = sorted((c for c in result.candidates if c.ok), key=lambda c: c.energy_J)
    if not ok:
        return ""
    rows = "\n".join(f"| {i + 1} | {c.pitch_rad:+.3f} | {c.thrust:.3f} | {c.energy_J:.1f} |" for i, c in enumerate(ok[:n]))
    return (f"Cheapest {min(n, len(ok))} of {len(ok)} feasible:\n\n| # | pitch [rad] | throttle | energy [J] |\n"
            f"|---|---|---|---|\n{rows}")


def format_live_sensitivity(frame, base_name: str, base_params) -> str:
    """The effect of the sliders against the chosen set, live (the same quantities as Table 4.3)."""
    inputs = frame.inputs
    name = md_escape(base_name)
    changes = []
    for mode in ("climb", "glide"):
        a, b = inputs.params.aero(mode), base_params.aero(mode)
        for n in COEFFICIENT_NAMES:
            va, vb = getattr(a, n), getattr(b, n)
            if va != vb:
                pct = f"{100.0 * (va - vb) / vb:+.1f} %" if vb else f"{va - vb:+.4g}"
                changes.append(f"{mode} {n} {pct}")
    for sec in ("airframe", "wind"):
        if getattr(inputs.params, sec) != getattr(base_params, sec):
            changes.append(sec)
    if not changes:
        return f"Baseline: **{name}** (its own coefficients). Move a coefficient slider to see its effect against it live."
    r, base = frame.result, frame.baseline
    if r is None or base is None or r.best is None or base.best is None:
        return f"Changed against **{name}**: {', '.join(changes)}. No feasible plan to compare."
    e, e0 = r.best.energy_J, base.best.energy_J
    d = f"{100.0 * (e - e0) / e0:+.2f} %" if e0 else "-"
    return (f"Changed against **{name}**: {', '.join(changes)}\n\n"
            f"| | {name} | now |\n|---|---|---|\n"
            f"| throttle | {base.best.thrust:.3f} | {r.best.thrust:.3f} |\n"
            f"| pitch [rad] | {base.best.pitch_rad:+.4f} | {r.best.pitch_rad:+.4f} |\n"
            f"| energy [J] | {e0:.1f} | {e:.1f} ({d}) |")


def format_log(log) -> str:
    if log is None:
        return "No log loaded."
    segs = log.segments()
    dropped = sum(log.rows_dropped.values()) if isinstance(log.rows_dropped, dict) else log.rows_dropped
    modes = ", ".join(f"#{i + 1} {s.mode} {s.t0_s:.1f}-{s.t1_s:.1f} s" for i, s in enumerate(segs)) or "none"
    return (f"**{md_escape(log.name)}**: {log.duration_s:.1f} s at {getattr(log, 'rate_hz', float('nan')):.0f} Hz, "
            f"{dropped} rows dropped; segments: {modes}")


def format_study_table(study) -> str:
    """Table 4.3 for the narrow panel (HTML): one row per change, per power model the optimal energy
    and its change against the baseline, the optimum's throttle and pitch on hover."""
    if study is None or not study.rows:
        return ""
    powers = list(dict.fromkeys(r.power for r in study.rows))
    changes: dict[tuple, dict[str, object]] = {}
    for r in study.rows:
        key = (r.mode or "", r.coefficient or "", 0.0 if r.mode is None else r.change_pct)
        changes.setdefault(key, {})[r.power] = r

    def cell(r) -> str:
        if r is None or r.energy_J is None or not math.isfinite(r.energy_J):
            return "<td>-</td>"
        d = "" if r.mode is None or r.energy_change_pct is None else f" <small>({r.energy_change_pct:+.2f} %)</small>"
        tip = html.escape(f"throttle {r.thrust:.4f}, pitch {r.pitch_rad:+.4f} rad" if r.thrust is not None else "")
        return f"<td title='{tip}' style='text-align:right;padding:1px 4px'>{r.energy_J:.1f}{d}</td>"

    head = "".join(f"<th style='padding:1px 4px'>{html.escape(p)} [J]</th>" for p in powers)
    body = []
    for (mode, coef, pct), row in sorted(changes.items(), key=lambda kv: (kv[0][0] != "", kv[0])):
        label = "baseline" if not mode else f"{html.escape(mode)} {html.escape(coef)} {pct:+g} %"
        body.append(f"<tr><td style='padding:1px 4px'>{label}</td>{''.join(cell(row.get(p)) for p in powers)}</tr>")
    return ("<table style='font-size:0.78em;border-collapse:collapse;width:100%'>"
            f"<tr style='background:#f1f3f5'><th style='text-align:left;padding:1px 4px'>change</th>{head}</tr>"
            + "".join(body) + "</table>")


def _swatch(css: str, dashed: bool = False, width: int = 22, height: int = 4) -> str:
    border = f"border-top:{height}px {'dashed' if dashed else 'solid'} {css};height:0" if css.startswith(("#", "rgb")) \
        else f"background:{css};height:{height}px"
    return f'<span style="display:inline-block;width:{width}px;{border};vertical-align:middle;margin:0 4px"></span>'


def format_legend(energy_range_J: tuple[float, float] | None) -> str:
    """The scene's key (HTML): the energy colour bar with its range, best and inspected path, climb and
    glide, switch crosses, guide lines and the log track."""
    lo, hi = energy_range_J if energy_range_J else (math.nan, math.nan)
    rng = f"{lo:.0f} J" if math.isfinite(lo) else "low"
    rng_hi = f"{hi:.0f} J" if math.isfinite(hi) else "high"
    bar = (f'<span style="display:inline-block;width:120px;height:9px;background:{ENERGY_CSS_GRADIENT};'
           'vertical-align:middle;margin:0 4px;border-radius:2px"></span>')
    return ('<div style="font-size:0.78em;line-height:1.7">'
            f"energy {rng}{bar}{rng_hi}<br>"
            f"{_swatch(BEST_COLOR, width=22, height=5)}best path "
            f"{_swatch(SELECTED_COLOR, height=4)}inspected<br>"
            f"{_swatch('#555', height=4)}climb (thick) {_swatch('#999', height=1)}glide (thin, lighter) "
            "<b>&#215;</b> switch<br>"
            f"{_swatch('#5a5a5a', dashed=True, height=2)}best glide through B "
            f"{_swatch('#c83c3c', dashed=True, height=2)}steepest climb from A<br>"
            f"{_swatch('#2ca02c', dashed=True, height=3)}flight log: measured altitude over distance flown, not a plan"
            "</div>")


def format_crosswind(report) -> list[str]:
    """The crosswind and the crab that holds the track (a :class:`model.planning.wind.CrosswindReport`),
    as warning lines."""
    if report is None:
        return []
    lines = [" ".join(line.split()) for line in report.describe()]
    lines += [f"**{w}**" for w in report.warnings]
    return lines


def format_leg(leg, report, inputs) -> str:
    """The Leg tab's summary: the leg (both altitudes, above home and AMSL) and the wind along and across."""
    parts = []
    if leg is not None:
        parts.append(f"**Leg**: {md_escape(leg.describe(), 400)}; B {leg.goal_alt_amsl_m:.1f} m AMSL")
    elif inputs is not None and inputs.leg.on_map:
        parts.append("*The leg is not placed: see the warnings.*")
    else:
        parts.append("*The leg is not on the map: tick the box above (A moves to home, x = 0).*")
    if report is not None:
        parts.append("**Wind**: " + "; ".join(md_escape(line, 300) for line in report.describe()))
        parts += [f"**{md_escape(w, 300)}**" for w in report.warnings]
    return "\n\n".join(parts)


# --------------------------------------------------------------------------------------------------
# the controls


@dataclass
class CoefficientControls:
    mode: str
    sliders: dict
    reset: object


def _limit_slider(gui, lim: Limit, value: float, **kw):
    return gui.add_slider(lim.label, lim.lo, lim.hi, lim.step, value, **kw)


def seed_step_marks(value: float, lim: Limit) -> tuple | None:
    """Slider marks at the seed's -30 %, 0 and +30 % steps of a coefficient's set value."""
    if value == 0:
        return None
    marks = [(value * (1 - SEED_STEP_PCT / 100), f"-{SEED_STEP_PCT:.0f}%"), (value, "set"),
             (value * (1 + SEED_STEP_PCT / 100), f"+{SEED_STEP_PCT:.0f}%")]
    return tuple((round(float(v), 10), t) for v, t in sorted(marks) if lim.lo <= v <= lim.hi)


def coefficient_slider_label(mode: str, name: str, value: float, base: float) -> str:
    """A coefficient slider's label with its change against the set ('CL1 (climb) [-] +30 %')."""
    label = coefficient_label(mode, name)
    if value == base:
        return label
    return f"{label} {100.0 * (value - base) / base:+.0f} %" if base else f"{label} {value - base:+.3g}"


class Panels:
    """Every control of one tab (built into ``gui``, a client's ``client.gui``).

    The result (findings badge, best path, mission summary, warnings, the scene's key) sits above the
    tabs. Extend a tab by adding a folder in its ``with`` block: the wiring in :mod:`dashboard.app`
    finds controls by attribute and every range in :data:`dashboard.limits.LIMITS`.
    """

    def __init__(self, gui, inputs, coef_sets: list[str], upload_cap_mb: float, max_logs: int = 4,
                 autopilot_cap_mb: float = 64.0):
        self.gui = gui
        L = LIMITS
        # the result in a panel of its own, docked above the controls: it stays on screen whatever tab
        # or folder the controls below are scrolled to
        self.result_panel = gui.add_panel()
        with self.result_panel.add_tab("Result"):
            self.badge = gui.add_html(format_badge(None))
            self.result_md = gui.add_markdown("*Planning ...*")
            self.mission_md = gui.add_markdown("")
            self.findings = gui.add_html("")
            self.warnings_md = gui.add_markdown("")
        with self.result_panel.add_tab("Key"):
            self.legend = gui.add_html(format_legend(None))
        self.result_panel.dock_above(gui.main_panel)
        tabs = gui.add_tab_group()
        self.tabs = tabs
        with tabs.add_tab("Plan"):
            with gui.add_folder("Start and goal [m]"):
                self.start_x = gui.add_number(L["start_x"].label, float(inputs.start_m[0]), step=L["start_x"].step)
                self.start_h = gui.add_number(L["start_h"].label, float(inputs.start_m[1]), min=L["start_h"].lo,
                                              step=L["start_h"].step)
                self.goal_x = gui.add_number(L["goal_x"].label, float(inputs.goal_m[0]), step=L["goal_x"].step)
                self.goal_h = gui.add_number(L["goal_h"].label, float(inputs.goal_m[1]), min=L["goal_h"].lo,
                                             step=L["goal_h"].step)
                self.frame_view = gui.add_button("Frame A and B")
                self.orbit = gui.add_checkbox("3D orbit (else side view)", False,
                                              hint="Free the camera to orbit; off: pan and zoom in the plane of flight")
            with gui.add_folder("Flight"):
                self.power = gui.add_dropdown("Power model", list(POWER_KINDS), initial_value=inputs.power)
                self.cubic_a2 = _limit_slider(gui, L["cubic_a2_W"], float(inputs.cubic_a2_W), disabled=inputs.power != "cubic")
                self.speed = _limit_slider(gui, L["airspeed_m_s"], float(inputs.airspeed_m_s))
                self.tol = _limit_slider(gui, L["tol_m"], float(inputs.tol_m))
                self.n_pitch = gui.add_slider(L["n_pitch"].label, int(L["n_pitch"].lo), int(L["n_pitch"].hi), 1,
                                              int(inputs.n_pitch))
                self.n_thrust = gui.add_slider(L["n_thrust"].label, int(L["n_thrust"].lo), int(L["n_thrust"].hi), 1,
                                               int(inputs.n_thrust))
                self.show_all = gui.add_checkbox("Show every feasible path", bool(inputs.show_all))
            self._build_constraints(gui, inputs)
            with gui.add_folder("Inspect a candidate", expand_by_default=False):
                self.cand = gui.add_dropdown("Candidate", [NO_CANDIDATE], initial_value=NO_CANDIDATE)
                self.pick_pitch = gui.add_number(L["pick_pitch"].label, 0.0, min=L["pick_pitch"].lo,
                                                 max=L["pick_pitch"].hi, step=L["pick_pitch"].step)
                self.pick_thrust = gui.add_number(L["pick_thrust"].label, 0.6, min=L["pick_thrust"].lo,
                                                  max=L["pick_thrust"].hi, step=L["pick_thrust"].step)
                self.pick = gui.add_button("Inspect nearest")
                self.cand_md = gui.add_markdown(format_candidate(None, None))
                self.cheapest_md = gui.add_markdown("")
            with gui.add_folder("Robird", expand_by_default=False):
                self.fly_t = _limit_slider(gui, L["fly_t"], 35.0)
                self.play = gui.add_button("Fly the best path")
                self.robird_scale = _limit_slider(gui, L["robird_scale"], 40.0)
        with tabs.add_tab("Leg"):
            self._build_map_tab(gui, inputs)
        with tabs.add_tab("Model"):
            self.coef_set = gui.add_dropdown("Coefficient set", coef_sets, initial_value=inputs.coef_set)
            self.coef: dict[str, CoefficientControls] = {}
            self.coef_limits: dict[tuple[str, str], Limit] = {}
            self.coef_base: dict[tuple[str, str], float] = {}
            for mode in ("glide", "climb"):
                with gui.add_folder(f"{mode.capitalize()} coefficients"):
                    aero = inputs.params.aero(mode)
                    sliders = {}
                    for n in COEFFICIENT_NAMES:
                        if mode == "glide" and n == "F_N":
                            continue  # no thrust while gliding
                        v = float(getattr(aero, n))
                        lim = coefficient_limit(mode, n, v)
                        self.coef_limits[(mode, n)] = lim
                        self.coef_base[(mode, n)] = v
                        sliders[n] = gui.add_slider(lim.label, lim.lo, lim.hi, lim.step, v, marks=seed_step_marks(v, lim),
                                                    hint=f"{n} of the {mode} set; marks at the seed's "
                                                         f"+-{SEED_STEP_PCT:.0f} % steps")
                    reset = gui.add_button(f"Reset {mode} coefficients")
                self.coef[mode] = CoefficientControls(mode, sliders, reset)
            with gui.add_folder("Airframe and wind"):
                af, w = inputs.params.airframe, inputs.params.wind
                self.mass = _limit_slider(gui, L["mass_kg"], float(af.mass_kg))
                self.area = _limit_slider(gui, L["area_m2"], float(af.area_m2))
                self.rho = _limit_slider(gui, L["rho_kg_m3"], float(af.rho_kg_m3))
                self.wind_x = _limit_slider(gui, L["wind_x"], float(w.x_m_s), disabled=bool(inputs.leg.wind_by_direction))
                self.wind_h = _limit_slider(gui, L["wind_h"], float(w.h_m_s))
                self.reset_airframe = gui.add_button("Reset airframe and wind")
        with tabs.add_tab("Sensitivity"):
            self.study_set = gui.add_dropdown("Coefficients", ["seed's three (Table 4.3)", "every coefficient"],
                                              initial_value="seed's three (Table 4.3)")
            self.study_pct = _limit_slider(gui, L["study_pct"], SEED_STEP_PCT)
            self.study_run = gui.add_button("Run the sensitivity study")
            self.study_progress = gui.add_progress_bar(0.0, visible=False)
            self.live_md = gui.add_markdown("Move a coefficient slider to see its effect live.")
            self.study_md = gui.add_markdown("*No study yet: press the button (every power model, refined optimum).*")
            self.study_table = gui.add_html("")
        with tabs.add_tab("Logs"):
            self.upload = gui.add_upload_button("Upload a flight log", mime_type=UPLOAD_MIME_TYPES)
            gui.add_markdown(f"<small>CSV in the canonical or a known export format, at most {upload_cap_mb:.0f} MB; "
                             f"ArduPilot DataFlash (.bin, .log), MAVLink telemetry (.tlog) or PX4 ULog (.ulg), at "
                             f"most {autopilot_cap_mb:.0f} MB (the upload is held in memory; longer logs: "
                             f"<code>robird dashboard --log FILE</code>). A tab keeps its last {max_logs} logs. The "
                             "browser says *uploaded* when the file arrived; the check follows below.</small>")
            self.log_status = gui.add_markdown("")
            self.log_pick = gui.add_dropdown("Overlaid log", ["(none)"], initial_value="(none)")
            self.segment = gui.add_dropdown("Segment", ["(none)"], initial_value="(none)")
            self.show_track = gui.add_checkbox("Show the log's track in the scene", True)
            self.log_md = gui.add_markdown("No log loaded.")
            self.fit_wind = gui.add_checkbox("Fit the wind too", False)
            self.fit = gui.add_button("Fit coefficients to this log")
            self.fit_md = gui.add_markdown("")
        with tabs.add_tab("Save"):
            gui.add_markdown("<small>A reload brings this tab's scenario back (kept in this browser). To send it to "
                             "a colleague, save it as a file: viser gives the server no access to the page's "
                             "address, so a link cannot carry it.</small>")
            self.save_scenario = gui.add_button("Save scenario (JSON)")
            self.load_scenario = gui.add_upload_button("Load scenario (JSON)", mime_type="application/json,.json")
            self.reset_scenario = gui.add_button("Reset to the defaults")
            with gui.add_folder("Downloads"):
                self.dl_plan_json = gui.add_button("Plan (JSON)")
                self.dl_plan_csv = gui.add_button("Best path samples (CSV)")
                self.dl_params = gui.add_button("Coefficient set (robird params JSON)")
                self.dl_study_csv = gui.add_button("Sensitivity table (CSV)", disabled=True)
                self.dl_study_html = gui.add_button("Sensitivity study page (HTML)", disabled=True)
            self.save_md = gui.add_markdown("")

    def _build_constraints(self, gui, inputs) -> None:
        """The constraints every plan respects (issue 13): a floor and the least airspeed at B."""
        L = LIMITS
        with gui.add_folder("Constraints"):
            self.min_altitude = gui.add_number(L["min_altitude_m"].label, float(inputs.min_altitude_m),
                                               min=L["min_altitude_m"].lo, step=L["min_altitude_m"].step,
                                               hint="No path may fly below it (drawn as the red dashed floor)")
            self.min_arrival = gui.add_number(L["min_arrival_m_s"].label, float(inputs.min_arrival_m_s),
                                              min=L["min_arrival_m_s"].lo, step=L["min_arrival_m_s"].step,
                                              hint="Paths that reach B slower are infeasible")

    def _build_map_tab(self, gui, inputs) -> None:
        """The leg on the map, the wind by direction and the export to the autopilot (issue 11)."""
        L, leg = LIMITS, inputs.leg
        self.on_map = gui.add_checkbox("Place the leg on the map", bool(leg.on_map),
                                       hint="A at home (x = 0), B along the heading at B x; the Map plot shows it")
        with gui.add_folder("Home (A's ground point)"):
            self.home_lat = gui.add_number(L["home_lat_deg"].label, float(leg.home_lat_deg), step=L["home_lat_deg"].step)
            self.home_lon = gui.add_number(L["home_lon_deg"].label, float(leg.home_lon_deg), step=L["home_lon_deg"].step)
            self.home_alt = gui.add_number(L["home_alt_amsl_m"].label, float(leg.home_alt_amsl_m),
                                           step=L["home_alt_amsl_m"].step)
            self.keep = gui.add_dropdown("When home moves, keep", list(KEEP_OPTIONS),
                                         initial_value=option_label(KEEP_OPTIONS, leg.keep))
        with gui.add_folder("B (goal)"):
            gui.add_markdown("<small>By heading and distance (the distance is the Plan tab's B x), or by "
                             "latitude and longitude: the other follows.</small>")
            self.heading = gui.add_number(L["heading_deg"].label, float(leg.heading_deg), step=L["heading_deg"].step)
            self.goal_lat = gui.add_number(L["goal_lat_deg"].label, float(leg.goal_lat_deg or leg.home_lat_deg),
                                           step=L["goal_lat_deg"].step)
            self.goal_lon = gui.add_number(L["goal_lon_deg"].label, float(leg.goal_lon_deg or leg.home_lon_deg),
                                           step=L["goal_lon_deg"].step)
            self.alt_ref = gui.add_dropdown("B altitude is", list(ALT_REF_OPTIONS),
                                            initial_value=option_label(ALT_REF_OPTIONS, leg.alt_ref))
            self.goal_alt = gui.add_number(L["goal_alt_m"].label, float(inputs.goal_m[1]), step=L["goal_alt_m"].step)
        with gui.add_folder("Wind by direction"):
            self.wind_dir_on = gui.add_checkbox("Wind by speed and direction", bool(leg.wind_by_direction),
                                                hint="Its part along the heading replaces the Model tab's wind x")
            self.wind_speed = gui.add_number(L["wind_speed_m_s"].label, float(leg.wind_speed_m_s), min=0.0,
                                             step=L["wind_speed_m_s"].step)
            self.wind_from = gui.add_number(L["wind_from_deg"].label, float(leg.wind_from_deg),
                                            step=L["wind_from_deg"].step)
        self.leg_md = gui.add_markdown(format_leg(None, None, inputs))
        with gui.add_folder("Export to the autopilot"):
            gui.add_markdown("<small>The flown path as an ArduPlane mission (a waypoint at the switch, one at B, "
                             "the climb's speed, the soaring throttle cut) and the glide polar as ArduPilot's "
                             "soaring parameters.</small>")
            self.export_plan = gui.add_button("Export QGroundControl plan (.plan)", disabled=not leg.on_map)
            self.export_wpl = gui.add_button("Export mission (.waypoints)", disabled=not leg.on_map)
            self.export_param = gui.add_button("Export soaring parameters (.param)")

    def set_leg(self, inputs) -> None:
        """The Leg tab's controls on ``inputs`` (after a change that moved them, a load or a reset)."""
        from dashboard.leg import goal_altitude_shown

        leg = inputs.leg
        self.set_value(self.on_map, bool(leg.on_map))
        for h, v in ((self.home_lat, leg.home_lat_deg), (self.home_lon, leg.home_lon_deg),
                     (self.home_alt, leg.home_alt_amsl_m), (self.heading, round(leg.heading_deg, 6)),
                     (self.wind_speed, leg.wind_speed_m_s), (self.wind_from, leg.wind_from_deg),
                     (self.goal_alt, round(goal_altitude_shown(leg, inputs.goal_m[1]), 2))):
            if abs(float(h.value) - float(v)) > 1e-9:
                h.value = float(v)
        if leg.goal_lat_deg is not None and leg.goal_lon_deg is not None:
            for h, v in ((self.goal_lat, leg.goal_lat_deg), (self.goal_lon, leg.goal_lon_deg)):
                if abs(float(h.value) - round(float(v), 7)) > 1e-9:
                    h.value = round(float(v), 7)
        self.set_value(self.keep, option_label(KEEP_OPTIONS, leg.keep))
        self.set_value(self.alt_ref, option_label(ALT_REF_OPTIONS, leg.alt_ref))
        self.set_value(self.wind_dir_on, bool(leg.wind_by_direction))
        for h, off in ((self.export_plan, not leg.on_map), (self.export_wpl, not leg.on_map),
                       (self.wind_x, bool(leg.wind_by_direction))):
            if h.disabled != off:
                h.disabled = off

    def set_constraints(self, inputs) -> None:
        for h, v in ((self.min_altitude, inputs.min_altitude_m), (self.min_arrival, inputs.min_arrival_m_s)):
            if abs(float(h.value) - float(v)) > 1e-9:
                h.value = float(v)

    # --- displayed values ------------------------------------------------------------------

    @staticmethod
    def set_value(handle, value) -> None:
        """Assign a control's value if it differs (the assignment fires on_update with client None)."""
        try:
            same = handle.value == value
        except Exception:
            same = False
        if not same:
            handle.value = value

    @staticmethod
    def set_text(handle, text: str) -> None:
        """Assign a markdown's (or HTML's) content if it changed."""
        if handle.content != text:
            handle.content = text

    def _place_slider(self, s, lim: Limit, v: float) -> None:
        if (s.min, s.max, s.step) != (lim.lo, lim.hi, lim.step):
            s.min, s.max, s.step = lim.lo, lim.hi, lim.step
        self.set_value(s, v)

    def recentre_coefficients(self, params, base=None) -> None:
        """Slider ranges, marks and labels around a (newly chosen) set ``base`` (default ``params``),
        each slider on ``params``'s value."""
        base = params if base is None else base
        for mode, ctl in self.coef.items():
            for n, s in ctl.sliders.items():
                b = float(getattr(base.aero(mode), n))
                v = float(getattr(params.aero(mode), n))
                lim = coefficient_limit(mode, n, b)
                if not lim.lo <= v <= lim.hi:
                    lim = lim.widened(v)
                self.coef_limits[(mode, n)] = lim
                if self.coef_base.get((mode, n)) != b:
                    self.coef_base[(mode, n)] = b
                    try:
                        from viser._gui_api import _build_slider_marks  # the marks prop has no public setter

                        s._marks = _build_slider_marks(seed_step_marks(b, lim))
                    except Exception:
                        pass
                self._place_slider(s, lim, v)
                self.label_coefficient(mode, n, v)

    def label_coefficient(self, mode: str, name: str, value: float) -> None:
        s = self.coef[mode].sliders[name]
        label = coefficient_slider_label(mode, name, value, self.coef_base[(mode, name)])
        if s.label != label:
            s.label = label

    def set_airframe(self, params) -> None:
        af, w = params.airframe, params.wind
        for h, v in ((self.mass, af.mass_kg), (self.area, af.area_m2), (self.rho, af.rho_kg_m3),
                     (self.wind_x, w.x_m_s), (self.wind_h, w.h_m_s)):
            if not h.min <= v <= h.max:
                h.min, h.max = min(h.min, v), max(h.max, v)
            self.set_value(h, float(v))

    def set_points(self, start_m, goal_m) -> None:
        for h, v in ((self.start_x, start_m[0]), (self.start_h, start_m[1]), (self.goal_x, goal_m[0]),
                     (self.goal_h, goal_m[1])):
            v = round(float(v), 2)
            if abs(float(h.value) - v) > 5e-3:
                h.value = v

    def set_flight(self, inputs) -> None:
        """The Plan tab's flight controls on ``inputs`` (after loading or restoring a scenario)."""
        self.set_value(self.power, inputs.power)
        self.cubic_a2.disabled = inputs.power != "cubic"
        for h, v in ((self.cubic_a2, inputs.cubic_a2_W), (self.speed, inputs.airspeed_m_s), (self.tol, inputs.tol_m)):
            if not h.min <= v <= h.max:
                h.min, h.max = min(h.min, v), max(h.max, v)
            self.set_value(h, float(v))
        self.set_value(self.n_pitch, int(inputs.n_pitch))
        self.set_value(self.n_thrust, int(inputs.n_thrust))
        self.set_value(self.show_all, bool(inputs.show_all))

    def set_options(self, handle, options: list[str], value: str | None = None) -> None:
        """New options for a dropdown; its value changes only when it is no longer among them (a choice
        the user just made, not yet recorded, must not be overwritten) or when ``value`` is given."""
        if list(handle.options) != list(options):
            handle.options = options  # viser moves the value to options[0] if it is gone
        if value is not None and value in options:
            self.set_value(handle, value)
