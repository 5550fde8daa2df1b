"""GUI folders and controls of one tab, and the plain-text (markdown) panels they show.

:class:`Panels` only builds controls and assigns their displayed values; which callback does what is
wired in :mod:`dashboard.app`. The ``format_*`` functions are pure (a frame in, markdown out) and
tested without a browser.

Units: the model is SI and radians; the GUI shows pitch in degrees *and* radians, and labels every
number with its unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


from model.flight.params import COEFFICIENT_NAMES, AeroCoefficients
from model.flight.power import POWER_KINDS

from dashboard.figures import POWER_LABELS

__all__ = [
    "Panels",
    "coefficient_range",
    "candidate_options",
    "format_result",
    "format_warnings",
    "format_candidate",
    "format_live_sensitivity",
    "format_log",
    "NO_CANDIDATE",
]

NO_CANDIDATE = "(none: best only)"
_COEF_UNITS = {"Cd1": "-", "Cd2": "1/rad", "CL1": "-", "CL2": "1/rad", "CdL": "-", "F_N": "N"}
#: Half-width of a coefficient slider's range, at least: +-60 % of the preset, or these absolute spans.
_MIN_SPAN = {"Cd1": 0.05, "Cd2": 0.2, "CL1": 0.2, "CL2": 0.3, "CdL": 10.0, "F_N": 2.0}
_NONNEGATIVE = {"CdL", "F_N"}


def coefficient_range(name: str, value: float, rel: float = 0.6) -> tuple[float, float, float]:
    """Slider (min, max, step) around a preset value: +-60 % of it, at least the absolute span of
    :data:`_MIN_SPAN` (coefficients near 0), never below 0 for CdL and F_N."""
    span = max(abs(value) * rel, _MIN_SPAN.get(name, 0.1))
    lo, hi = value - span, value + span
    if name in _NONNEGATIVE:
        lo = max(lo, 0.0)
    step = 10 ** math.floor(math.log10(span / 200.0))
    lo, hi = math.floor(lo / step) * step, math.ceil(hi / step) * step
    return float(round(lo, 10)), float(round(hi, 10)), float(step)


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):+.2f} deg" if rad is not None and math.isfinite(rad) else "-"


def _num(v, nd: int = 3, unit: str = "") -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.{nd}f}{(' ' + unit) if unit else ''}"


def candidate_options(result) -> tuple[list[str], dict[str, tuple[float, float]]]:
    """Dropdown labels of the feasible candidates, cheapest first, and the (pitch, throttle) of each.

    Labels name the grid node only (not its energy), so a choice survives re-planning."""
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
    """The result panel: best and refined optimum, glide, candidates, colours, plan time."""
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
        colours = (f"; path colour = energy, {min(e):.0f} J (dark) to {max(e):.0f} J (yellow)" if e else "")
        lines.append(f"Candidates: {ok} of {len(r.candidates)} feasible{(' (' + rest + ', hidden)') if rest else ''}{colours}")
    pw = r.scenario.power_model()
    lines.append(f"Power: {pw.describe()}")
    stale = " (inputs invalid: showing the last valid plan)" if frame.error else ""
    lines.append(f"<small>update #{frame.version} · plan {r.elapsed_s * 1e3:.0f} ms{stale}</small>")
    return "\n\n".join(lines)


def format_warnings(frame) -> str:
    """Warnings in plain words: invalid inputs, unreachable goal, top speed, stalls, log problems."""
    items = []
    if frame.error:
        items.append(f"**Invalid input**: {frame.error}")
    r = frame.result
    if r is not None:
        items += list(r.warnings)
    if getattr(frame, "overlay_error", None):
        items.append(f"Log overlay: {frame.overlay_error}")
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


def format_live_sensitivity(frame, base_name: str, base_params) -> str:
    """The effect of the sliders against the chosen set, live (the same quantities as Table 4.3)."""
    inputs = frame.inputs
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
        return f"Move a coefficient slider to see its effect against **{base_name}** live."
    r, base = frame.result, frame.baseline
    if r is None or base is None or r.best is None or base.best is None:
        return f"Changed: {', '.join(changes)}. No feasible plan to compare."
    e, e0 = r.best.energy_J, base.best.energy_J
    d = f"{100.0 * (e - e0) / e0:+.2f} %" if e0 else "-"
    return (f"Changed against **{base_name}**: {', '.join(changes)}\n\n"
            f"| | {base_name} | now |\n|---|---|---|\n"
            f"| throttle | {base.best.thrust:.3f} | {r.best.thrust:.3f} |\n"
            f"| pitch [rad] | {base.best.pitch_rad:+.4f} | {r.best.pitch_rad:+.4f} |\n"
            f"| energy [J] | {e0:.1f} | {e:.1f} ({d}) |")


def format_log(log) -> str:
    if log is None:
        return "No log loaded."
    segs = log.segments()
    dropped = sum(log.rows_dropped.values()) if isinstance(log.rows_dropped, dict) else log.rows_dropped
    modes = ", ".join(f"#{i + 1} {s.mode} {s.t0_s:.1f}-{s.t1_s:.1f} s" for i, s in enumerate(segs)) or "none"
    return (f"**{log.name}**: {log.duration_s:.1f} s at {getattr(log, 'rate_hz', float('nan')):.0f} Hz, "
            f"{dropped} rows dropped; segments: {modes}")


# --------------------------------------------------------------------------------------------------
# the controls


@dataclass
class CoefficientControls:
    mode: str
    sliders: dict
    reset: object


class Panels:
    """Every control of one tab (built into ``gui``, a client's ``client.gui``)."""

    def __init__(self, gui, inputs, coef_sets: list[str], upload_cap_mb: float):
        self.gui = gui
        with gui.add_folder("Result"):
            self.result_md = gui.add_markdown("*Planning ...*")
            self.warnings_md = gui.add_markdown("")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Plan"):
            with gui.add_folder("Start and goal [m]"):
                self.start_x = gui.add_number("A x [m]", float(inputs.start_m[0]), step=0.1)
                self.start_h = gui.add_number("A altitude [m]", float(inputs.start_m[1]), min=0.0, step=0.1)
                self.goal_x = gui.add_number("B x [m]", float(inputs.goal_m[0]), step=0.1)
                self.goal_h = gui.add_number("B altitude [m]", float(inputs.goal_m[1]), min=0.0, step=0.1)
                self.frame_view = gui.add_button("Frame A and B")
            with gui.add_folder("Flight"):
                self.power = gui.add_dropdown("Power model", list(POWER_KINDS), initial_value=inputs.power)
                self.cubic_a2 = gui.add_slider("Cubic t^2 coeff. [W]", -200.0, 200.0, 1.0, float(inputs.cubic_a2_W),
                                               disabled=inputs.power != "cubic")
                self.speed = gui.add_slider("Initial speed [m/s]", 3.0, 25.0, 0.1, float(inputs.airspeed_m_s))
                self.tol = gui.add_slider("Arrival tolerance [m]", 0.02, 2.0, 0.01, float(inputs.tol_m))
                self.n_pitch = gui.add_slider("Grid pitches", 3, 61, 1, int(inputs.n_pitch))
                self.n_thrust = gui.add_slider("Grid throttles", 2, 41, 1, int(inputs.n_thrust))
                self.show_all = gui.add_checkbox("Show every feasible path", True)
            with gui.add_folder("Inspect a candidate", expand_by_default=False):
                self.cand = gui.add_dropdown("Candidate", [NO_CANDIDATE], initial_value=NO_CANDIDATE)
                self.pick_pitch = gui.add_number("Pitch [rad]", 0.0, min=-1.5, max=1.5, step=0.001)
                self.pick_thrust = gui.add_number("Throttle [-]", 0.6, min=0.0, max=1.0, step=0.001)
                self.pick = gui.add_button("Inspect nearest")
                self.cand_md = gui.add_markdown(format_candidate(None, None))
            with gui.add_folder("Robird", expand_by_default=False):
                self.fly_t = gui.add_slider("Robird along best path [%]", 0.0, 100.0, 0.5, 35.0)
                self.play = gui.add_button("Fly the best path")
                self.robird_scale = gui.add_slider("Robird size [x real]", 1.0, 80.0, 1.0, 40.0)
        with tabs.add_tab("Model"):
            self.coef_set = gui.add_dropdown("Coefficient set", coef_sets, initial_value=inputs.coef_set)
            self.coef: dict[str, CoefficientControls] = {}
            for mode in ("glide", "climb"):
                with gui.add_folder(f"{mode.capitalize()} coefficients"):
                    aero = inputs.params.aero(mode)
                    sliders = {}
                    for n in COEFFICIENT_NAMES:
                        if mode == "glide" and n == "F_N":
                            continue  # no thrust while gliding
                        lo, hi, step = coefficient_range(n, getattr(aero, n))
                        sliders[n] = gui.add_slider(f"{n} ({mode}) [{_COEF_UNITS[n]}]", lo, hi, step, float(getattr(aero, n)))
                    reset = gui.add_button(f"Reset {mode} coefficients")
                self.coef[mode] = CoefficientControls(mode, sliders, reset)
            with gui.add_folder("Airframe and wind"):
                af, w = inputs.params.airframe, inputs.params.wind
                self.mass = gui.add_slider("Mass [kg]", 0.3, 1.5, 0.01, float(af.mass_kg))
                self.area = gui.add_slider("Wing area [m^2]", 0.08, 0.5, 0.005, float(af.area_m2))
                self.rho = gui.add_slider("Air density [kg/m^3]", 0.9, 1.35, 0.005, float(af.rho_kg_m3))
                self.wind_x = gui.add_slider("Wind x [m/s] (+ tail)", -10.0, 10.0, 0.1, float(w.x_m_s))
                self.wind_h = gui.add_slider("Wind up [m/s]", -3.0, 3.0, 0.05, float(w.h_m_s))
                self.reset_airframe = gui.add_button("Reset airframe and wind")
        with tabs.add_tab("Sensitivity"):
            self.study_set = gui.add_dropdown("Coefficients", ["seed's three (Table 4.3)", "every coefficient"],
                                              initial_value="seed's three (Table 4.3)")
            self.study_pct = gui.add_slider("Change [+- %]", 5.0, 60.0, 5.0, 30.0)
            self.study_run = gui.add_button("Run the sensitivity study")
            self.study_progress = gui.add_progress_bar(0.0, visible=False)
            self.live_md = gui.add_markdown("Move a coefficient slider to see its effect live.")
            self.tornado = None  # created with the first study (keeps plotly.js off the wire until needed)
            self.study_md = gui.add_markdown("*No study yet: press the button (every power model, refined optimum).*")
        with tabs.add_tab("Logs"):
            self.upload = gui.add_upload_button("Upload a flight log (CSV)", mime_type="text/csv,.csv")
            gui.add_markdown(f"<small>CSV in the canonical or a known export format, at most {upload_cap_mb:.0f} MB "
                             "(larger files are refused).</small>")
            self.log_pick = gui.add_dropdown("Overlaid log", ["(none)"], initial_value="(none)")
            self.segment = gui.add_dropdown("Segment", ["(none)"], initial_value="(none)")
            self.log_md = gui.add_markdown("No log loaded.")
            self.fit_wind = gui.add_checkbox("Fit the wind too", False)
            self.fit = gui.add_button("Fit coefficients to this log")
            self.fit_md = gui.add_markdown("")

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
        """Assign a markdown's content if it changed."""
        if handle.content != text:
            handle.content = text

    def set_coefficients(self, params) -> None:
        """Put the sliders on ``params`` (after switching or resetting a set), ranges around its values."""
        for mode, ctl in self.coef.items():
            aero: AeroCoefficients = params.aero(mode)
            for n, s in ctl.sliders.items():
                v = float(getattr(aero, n))
                if not (s.min <= v <= s.max):
                    lo, hi, step = coefficient_range(n, v)
                    s.min, s.max, s.step = lo, hi, step
                self.set_value(s, v)

    def recentre_coefficients(self, params) -> None:
        """New slider ranges around a newly chosen set."""
        for mode, ctl in self.coef.items():
            aero = params.aero(mode)
            for n, s in ctl.sliders.items():
                v = float(getattr(aero, n))
                lo, hi, step = coefficient_range(n, v)
                s.min, s.max, s.step = lo, hi, step
                self.set_value(s, v)

    def set_airframe(self, params) -> None:
        af, w = params.airframe, params.wind
        for h, v in ((self.mass, af.mass_kg), (self.area, af.area_m2), (self.rho, af.rho_kg_m3),
                     (self.wind_x, w.x_m_s), (self.wind_h, w.h_m_s)):
            self.set_value(h, float(v))

    def set_points(self, start_m, goal_m) -> None:
        for h, v in ((self.start_x, start_m[0]), (self.start_h, start_m[1]), (self.goal_x, goal_m[0]),
                     (self.goal_h, goal_m[1])):
            v = round(float(v), 2)
            if abs(float(h.value) - v) > 5e-3:
                h.value = v

    def set_options(self, handle, options: list[str], value: str) -> None:
        if list(handle.options) != list(options):
            handle.options = options
        self.set_value(handle, value if value in options else options[0])

    @staticmethod
    def power_label(kind: str) -> str:
        return POWER_LABELS.get(kind, kind)
