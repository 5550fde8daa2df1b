"""``robird inspect`` and ``robird fit``: flight logs on the command line (plugged in by model/cli.py)."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import TYPE_CHECKING

from model.cli.options import CliError, add_params_options, params_from_args
from model.logs.flight_log import SegmentOptions

if TYPE_CHECKING:
    from model.logs import FlightLog

__all__ = ["register", "format_inspect", "format_fit"]


def _add_log_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--columns", metavar="MAP", default=None,
                   help="field=column pairs, e.g. time=TimeUS,speed=GPS.Spd,altitude=BARO.Alt,pitch=ATT.Pitch,throttle=CTUN.ThO")
    p.add_argument("--units", metavar="MAP", default=None,
                   help="field=unit pairs, e.g. time=us,speed=km/h,altitude=ft,pitch=deg,throttle=percent")
    p.add_argument("--max-gap", type=float, default=1.0, metavar="S", help="longest time without a sample [s] (default 1)")
    p.add_argument("--rate", type=float, default=None, metavar="HZ", help="rate of the common time base (default: the log's)")
    d = SegmentOptions()
    p.add_argument("--glide-throttle", type=float, default=d.glide_throttle, metavar="T",
                   help="throttle at or below which the Robird glides (default %(default)s)")
    p.add_argument("--min-segment", type=float, default=d.min_segment_s, metavar="S", help="shortest segment [s] (default %(default)s)")
    p.add_argument("--trim", type=float, default=d.trim_s, metavar="S", help="cut from both ends of each segment [s] (default %(default)s)")
    p.add_argument("--smooth", type=float, default=d.smooth_s, metavar="S",
                   help="Savitzky-Golay window for the vertical velocity [s] (default %(default)s)")
    p.add_argument("--n-initial", type=int, default=d.n_initial, metavar="N",
                   help="samples averaged for the initial condition (default %(default)s, the seed's)")
    p.add_argument("--no-mode-split", action="store_true",
                   help="do not cut segments where an autopilot log's flight mode changes (the throttle rule only)")


def _segment_options(args: argparse.Namespace) -> SegmentOptions:
    return SegmentOptions(glide_throttle=args.glide_throttle, min_segment_s=args.min_segment, trim_s=args.trim,
                          smooth_s=args.smooth, n_initial=args.n_initial, split_on_mode=not args.no_mode_split)


def _load_all(args: argparse.Namespace) -> list[FlightLog]:
    from model.logs import load_log, parse_mapping, parse_units

    columns, units = parse_mapping(args.columns), parse_units(args.units)
    logs = []
    for path in args.logs:
        line = _ProgressLine(str(path))
        try:
            logs.append(load_log(path, columns=columns, units=units, max_gap_s=args.max_gap, rate_hz=args.rate, progress=line))
        finally:
            line.clear()
    names = [lg.name for lg in logs]
    if len(set(names)) != len(names):
        raise CliError(f"logs: two logs share a file name ({', '.join(names)}); rename one")
    return logs


class _ProgressLine:
    """``reading NAME: 45 % of 266 MB, 38 MB/s`` on stderr, redrawn in place, once a read takes over a
    second and only on a terminal (a pipe or a test sees nothing)."""

    def __init__(self, name: str, stream=None) -> None:
        self._name = name
        self._stream = stream or sys.stderr
        self._tty = bool(getattr(self._stream, "isatty", lambda: False)())
        self._start = time.perf_counter()
        self._last = 0.0
        self._drawn = False

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if not self._tty or now - self._start < 1.0 or now - self._last < 0.2 or total <= 0:
            return
        self._last = now
        rate = done / 2**20 / (now - self._start)
        self._stream.write(f"\rreading {self._name}: {100 * done / total:3.0f} % of {total / 2**20:.0f} MB, {rate:.0f} MB/s ")
        self._stream.flush()
        self._drawn = True

    def clear(self) -> None:
        """Erase the line (before the report, or the one-line error)."""
        if self._drawn:
            self._stream.write("\r\x1b[K")
            self._stream.flush()
            self._drawn = False


def _field_of(canonical: str) -> str:
    from model.logs import FIELDS

    return next((k for k, f in FIELDS.items() if f.canonical == canonical), "")


def _f(v: float, nd: int = 3) -> str:
    return "-" if v is None or not math.isfinite(v) else f"{v:.{nd}f}"


# --------------------------------------------------------------------------------------------------
# inspect


def format_inspect(log: FlightLog, options: SegmentOptions) -> str:
    """The readable report of ``robird inspect``."""
    read = "messages decoded" if log.mapping_origin.get("time") == "message" else "rows read"
    lines = [f"{log.name}: {log.rows_read} {read}, {log.duration_s:.2f} s of flight; rows at {log.source_rate_hz:g} Hz, "
             f"common time base {log.rate_hz:g} Hz ({len(log.data)} samples)"]
    lines.append("  mapping:")
    from model.logs import FIELDS

    for key, unit in log.units.items():
        canon = FIELDS[key].canonical
        lines.append(f"    {canon:<20} <- {log.mapping.get(canon, '?')!s:<22} [{unit}, {log.mapping_origin[key]}]")
    if "speed" not in log.units:
        lines.append(f"    {'ground_speed_m_s':<20} <- {log.mapping['ground_speed_m_s']} [derived]")
    if log.rows_dropped:
        lines.append("  rows dropped: " + "; ".join(f"{n} {why}" for why, n in log.rows_dropped.items()))
    else:
        lines.append("  rows dropped: none")
    for note in log.notes:
        lines.append(f"  note: {note}")
    segs, skipped = log.split(options)
    lines.append(f"  segments (glide at throttle <= {options.glide_throttle:g}, at least {options.min_segment_s:g} s): "
                 f"{sum(s.mode == 'glide' for s in segs)} glide, {sum(s.mode == 'climb' for s in segs)} climb")
    if log.modes:
        lines.append("  flight modes: " + ", ".join(f"{m.mode} " + ("from the start" if m.t_s <= 0 else f"at {m.t_s:.2f} s")
                                                 for m in log.modes))
        cuts = [c for s in (*segs, *skipped) for c in (s.cut_start, s.cut_end)]
        by_mode = sorted({c.split(" + ")[-1] for c in cuts if "MODE" in c})
        rule = "cut by the throttle rule" + (f" and by MODE changes ({', '.join(by_mode)})" if by_mode else
                                             (", not by MODE (--no-mode-split)" if not options.split_on_mode else ""))
        lines.append(f"  {rule}; each segment's cuts at its start | end:")
    if segs:
        head = "     #  mode    t0 [s]   t1 [s]  pitch [rad] ( [deg])  throttle  vx0 [m/s]  vh0 [m/s]  climb rate  power [W]"
        lines.append(head + ("  flight mode  cut at start | end" if log.modes else ""))
        for s in segs:
            lines.append(f"    {s.index:2d}  {s.mode:<5} {s.t0_s:8.2f} {s.t1_s:8.2f}  {s.pitch_rad:+11.4f} ({math.degrees(s.pitch_rad):+6.2f})"
                         f"  {s.throttle:8.3f}  {s.vx0_m_s:9.2f}  {s.vh0_m_s:+9.2f}  {s.climb_rate_m_s:+10.2f}  {_f(s.power_W, 1):>9}"
                         + (f"  {s.flight_mode:<11}  {s.cut_start} | {s.cut_end}" if log.modes else ""))
    for s in skipped:
        lines.append(f"  skipped: {s.mode} {s.t0_s:.2f}-{s.t1_s:.2f} s ({s.reason})"
                     + (f", {s.flight_mode}, cut {s.cut_start} | {s.cut_end}" if log.modes else ""))
    return "\n".join(lines)


def _inspect_dict(log: FlightLog, options: SegmentOptions) -> dict:
    segs, skipped = log.split(options)
    return {
        "name": log.name, "rows_read": log.rows_read, "rows_dropped": log.rows_dropped, "notes": log.notes,
        "mapping": log.mapping, "units": log.units, "mapping_origin": log.mapping_origin,
        "duration_s": log.duration_s, "source_rate_hz": log.source_rate_hz, "rate_hz": log.rate_hz,
        "segments": [{"index": s.index, "mode": s.mode, "t0_s": s.t0_s, "t1_s": s.t1_s, "pitch_rad": s.pitch_rad,
                      "throttle": s.throttle, "vx0_m_s": s.vx0_m_s, "vh0_m_s": s.vh0_m_s,
                      "climb_rate_m_s": s.climb_rate_m_s, "power_W": None if math.isnan(s.power_W) else s.power_W,
                      "flight_mode": s.flight_mode, "cut_start": s.cut_start, "cut_end": s.cut_end}
                     for s in segs],
        "skipped": [{"mode": s.mode, "t0_s": s.t0_s, "t1_s": s.t1_s, "reason": s.reason, "flight_mode": s.flight_mode,
                     "cut_start": s.cut_start, "cut_end": s.cut_end} for s in skipped],
        "modes": [{"t_s": m.t_s, "mode": m.mode} for m in log.modes],
    }


def _cmd_inspect(args: argparse.Namespace) -> int:
    options = _segment_options(args)
    logs = _load_all(args)
    if args.json:
        print(json.dumps([_inspect_dict(lg, options) for lg in logs] if len(logs) > 1 else _inspect_dict(logs[0], options), indent=2))
        return 0
    print("\n\n".join(format_inspect(lg, options) for lg in logs))
    return 0


# --------------------------------------------------------------------------------------------------
# fit


def _chan(name: str) -> str:
    return {"vx_m_s": "vx", "airspeed_m_s": "airspeed", "vh_m_s": "vh"}.get(name, name)


def _format_coefficients(result, start) -> list[str]:
    from model.logs.identifiability import percent as _pct

    lines = ["  coefficient      estimate    std err      start  prior width  set by (std err in prior widths)"]
    for n in result.names:
        if result.prior:
            width = result.prior[n][1]
            ratio = result.stderr[n] / width if width > 0 else float("nan")
            who = "the logs" if ratio <= 0.3 else ("the prior" if ratio >= 0.8 else "logs and prior")
            tail = f"{result.prior[n][1]:11.3g}  {who} ({_pct(ratio)})"
        else:
            tail = f"{'(none)':>11}"
        lines.append(f"  {n:<10} {result.coefficients[n]:+13.5g} {result.stderr[n]:10.3g} {getattr(start, n):+10.5g} {tail}")
    if result.bounds_active:
        lines.append("  at their physical bound (0): " + ", ".join(result.bounds_active))
    if len(result.names) > 1:
        lines.append("  correlations: " + " ".join(f"{n:>6}" for n in result.names))
        for i, n in enumerate(result.names):
            lines.append(f"  {n:>12}  " + " ".join(f"{result.correlation[i, j]:+6.2f}" for j in range(len(result.names))))
    return lines


def _format_identifiability(result) -> list[str]:
    if not result.identifiability:
        return []
    lines = ["  what the logs determine (combinations of coefficients, best determined first):"]
    for d in result.identifiability:
        lines.append(f"    {d.words}")
    if result.correlated:
        pairs = "; ".join(f"{a} and {b} ({r:+.2f})" for a, b, r in result.correlated)
        lines.append(f"  the logs tell only a combination of (correlation from the logs alone above 0.95): {pairs}")
    return lines


def _ekf_text(ekf: dict | None) -> str:
    if not ekf:
        return ""
    along = ekf["along_track_m_s"]
    where = (f"along the track {along:+.2f} m/s" if math.isfinite(along)
             else f"{ekf['speed_m_s']:.2f} m/s (the log gives no track direction to project it on)")
    return f"EKF wind {where} (north {ekf['north_m_s']:+.2f}, east {ekf['east_m_s']:+.2f} m/s)"


def _format_wind(result) -> list[str]:
    lines = []
    logs = list(result.mae)
    for log in logs:
        ekf = _ekf_text(result.ekf_wind.get(log))
        if result.wind is not None and log in result.wind:
            w, se = result.wind[log], result.wind_stderr[log]
            if result.wind_source == "airspeed":
                line = f"  wind on {log} (ground speed minus airspeed): x = {w.x_m_s:+.3f} +- {se.x_m_s:.3f} m/s"
            else:
                line = (f"  wind on {log}: x = {w.x_m_s:+.3f} +- {se.x_m_s:.3f} m/s, h = {w.h_m_s:+.3f}"
                        + (f" +- {se.h_m_s:.3f}" if se.h_m_s else " (held)") + " m/s")
            lines.append(line + (f"; {ekf}" if ekf else ""))
        elif ekf:
            lines.append(f"  {log}: {ekf} (no wind fitted: --wind fits one from GPS alone)")
    if result.segment_wind:
        lines.append("  wind per segment (ground speed minus airspeed) [m/s]: "
                     + "; ".join(f"{lab.split(' ', 1)[0]} {v:+.2f} +- {s:.2f}" for lab, (v, s) in result.segment_wind.items()))
    return lines


def _format_errors(result) -> list[str]:
    k1, k2 = result.channels
    c1, c2 = ("air" if k1 == "airspeed_m_s" else "vx"), "vh"
    lines = ["  errors per log [m/s], initial speeds fitted" + (" (air: airspeed)" if c1 == "air" else "") + ":",
             f"    {'':<26} MAE {c1}   MAE {c2}  RMSE {c1}  RMSE {c2}  bias {c1}  bias {c2}"]
    for log in result.mae:
        m, r, b = result.mae[log], result.rmse[log], result.bias[log]
        lines.append(f"    {log:<26} {m[k1]:8.4f} {m[k2]:8.4f} {r[k1]:8.4f} {r[k2]:8.4f} {b[k1]:+8.4f} {b[k2]:+8.4f}")
    if result.prediction:
        lines.append("  predicted from each segment's first sample, nothing refitted (the set as a planner flies it):")
        lines.append(f"    {'':<26}RMSE {c1}  RMSE {c2}")
        for log, r in result.prediction.items():
            lines.append(f"    {log:<26} {r[k1]:8.4f} {r[k2]:8.4f}")
    return lines


def _format_envelope_and_checks(result) -> list[str]:
    lines = []
    e = result.envelope
    if e is not None:
        lines.append(f"  validity envelope (stored with the set): alpha [{e.alpha_rad[0]:+.3f}, {e.alpha_rad[1]:+.3f}] rad, "
                     f"airspeed [{e.airspeed_m_s[0]:.2f}, {e.airspeed_m_s[1]:.2f}] m/s, pitch [{e.pitch_rad[0]:+.3f}, "
                     f"{e.pitch_rad[1]:+.3f}] rad, throttle [{e.throttle[0]:.2f}, {e.throttle[1]:.2f}]")
    if not result.findings:
        lines.append(f"  physical checks of the fitted {result.mode} set: pass")
    else:
        lines.append(f"  physical checks of the fitted {result.mode} set: FAIL")
        for f in result.findings:
            lines.append(f"    {f.code}: {f.message}")
    return lines


def _format_cross(ct) -> list[str]:
    if ct is None:
        return []
    # the seed's layout: sets C1, C2, ... (fitted on log 1, 2, ...) as columns, logs as rows
    short = {s: (f"C{i + 1}" if s != "joint" else "joint") for i, s in enumerate(ct.sets)}
    chans = list(next(iter(next(iter(ct.mae.values())).values())))
    lines = ["  cross table (Tables 3.1/3.2): MAE [m/s] of each coefficient set (columns) on each log (rows)"]
    for s in ct.sets:
        if s != "joint":
            lines.append(f"    {short[s]} = {s}")
    lines.append("    " + " " * 26 + "".join(f"{short[s]:>17}" for s in ct.sets))
    lines.append("    " + " " * 26 + "".join(f"{_chan(chans[0]):>9}{_chan(chans[1]):>8}" for _ in ct.sets))
    for log in ct.logs:
        cells = "".join(f"{ct.mae[s][log][chans[0]]:9.4f}{ct.mae[s][log][chans[1]]:8.4f}" for s in ct.sets)
        lines.append(f"    {log:<26}{cells}")
    return lines


def format_fit(result, start) -> str:
    """The readable report of ``robird fit`` (``start``: the coefficient set the fit started from)."""
    against = "airspeed" if result.channels[0] == "airspeed_m_s" else "GPS ground speed"
    how = "each segment flown from its mode switch (transient included)" if result.from_switch else \
        "each segment flown from its trimmed start"
    prior = "with a prior on the start set" if result.prior else "without a prior"
    lines = [f"{result.mode} fit on {len(result.mae)} log(s), {len(result.segments)} segment(s), {result.n_samples} samples "
             f"against {against} and vertical speed, {how}, {prior}; "
             f"{'converged' if result.success else 'NOT converged'} ({result.message})"]
    lines += _format_coefficients(result, start)
    lines += _format_identifiability(result)
    lines += _format_wind(result)
    lines += _format_errors(result)
    lines += _format_envelope_and_checks(result)
    lines += _format_cross(result.cross_table)
    return "\n".join(lines)


def _cmd_fit(args: argparse.Namespace) -> int:
    from model.logs.identify import fit, fit_power
    from model.flight.params import dump_params
    from model.flight.presets import get_preset

    options = _segment_options(args)
    # start from the calibrated preset unless told otherwise: the seed's climb set runs away to
    # 100 m/s, a start from which the optimiser flies the climbs into reverse
    params = params_from_args(args) if (args.params or args.preset) else get_preset("calibrated")
    names = None
    if args.names:
        names = tuple(n.strip() for n in args.names.split(",") if n.strip())
    logs = _load_all(args)
    if args.vertical_wind and not args.wind:
        raise CliError("--vertical-wind: only together with --wind")
    if args.prior_scale < 0 or not math.isfinite(args.prior_scale):
        raise CliError(f"--prior-scale: must be a number >= 0, got {args.prior_scale:g}")
    wind = ("xh" if args.vertical_wind else "x") if args.wind else False
    result = fit(logs, args.mode, params, wind=wind, names=names, fit_initial=not args.seed_initial,
                 options=options, cross=not args.no_cross, prior_scale=args.prior_scale,
                 from_switch=not args.trimmed_start, use_airspeed=False if args.no_airspeed else None)
    power = fit_power(logs, args.power, options) if args.power else None
    refused = bool(args.out) and bool(result.findings) and not args.force
    if args.out and not refused:
        dump_params(result.params, args.out)
    if args.json:
        d = result.to_dict()
        d["logs"] = {lg.name: {"mapping": lg.mapping, "units": lg.units, "rows_dropped": lg.rows_dropped} for lg in logs}
        if power is not None:
            d["power"] = {"kind": power.kind, "coefficients_W": list(power.coefficients_W), "describe": power.describe()}
        if args.out:
            d["written"] = None if refused else args.out
        print(json.dumps(d, indent=2))
    else:
        for lg in logs:
            cols = ", ".join(f"{canon} <- {src} [{lg.units.get(k, 'derived')}]" for canon, src in lg.mapping.items()
                             for k in [_field_of(canon)])
            dropped = "; ".join(f"{n} {why}" for why, n in lg.rows_dropped.items()) or "none"
            print(f"read {lg.name}: {cols}; rows dropped: {dropped}")
        print(format_fit(result, params.aero(args.mode)))
        if power is not None:
            print(f"  power model from the logs' voltage and current: {power.describe()}")
        if args.out and not refused:
            print(f"  wrote {args.out} (the `robird params` format, fitted {args.mode} set and its envelope in place)"
                  + (" although it fails the physical checks (--force)" if result.findings else ""))
    if refused:
        codes = ", ".join(sorted({f.code for f in result.findings}))
        print(f"robird fit: error: not writing {args.out}: the fitted {args.mode} set fails the physical check(s) {codes}; "
              "--force writes it anyway", file=sys.stderr)
        return 4
    return 0 if result.success else 3


def register(sub) -> None:
    """Add ``inspect`` and ``fit`` to the ``robird`` sub-commands."""
    p = sub.add_parser("inspect", help="read flight logs and show mapping, rate, segments, rows dropped")
    p.add_argument("logs", nargs="+", metavar="LOG", help="flight logs: CSV, DataFlash .bin/.log, MAVLink .tlog, PX4 .ulg")
    _add_log_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_inspect)

    p = sub.add_parser("fit", help="fit the glide or climb coefficient set to flight logs")
    p.add_argument("logs", nargs="+", metavar="LOG", help="flight logs: CSV, DataFlash .bin/.log, MAVLink .tlog, PX4 .ulg")
    p.add_argument("--mode", choices=("glide", "climb"), required=True)
    p.add_argument("--wind", action="store_true",
                   help="also fit a constant horizontal wind per log (GPS only: with an airspeed column the wind "
                        "follows from ground speed minus airspeed)")
    p.add_argument("--vertical-wind", action="store_true",
                   help="with --wind, also fit a vertical wind per log (weakly identified: it trades off against the sink rate)")
    p.add_argument("--names", metavar="LIST", default=None, help="fit only these coefficients, e.g. Cd1,Cd2 (default all)")
    p.add_argument("--seed-initial", action="store_true",
                   help="hold each segment's initial velocity at the measurement instead of fitting it (the velocity just "
                        "before its switch; with --trimmed-start the mean of its first samples, as the seed did)")
    p.add_argument("--no-cross", action="store_true", help="skip the per-log fits and the cross table")
    p.add_argument("--power", choices=("linear", "quadratic", "cubic"), default=None,
                   help="also fit this power model to the logs' voltage and current")
    p.add_argument("--json", action="store_true", help="print JSON (coefficients, stderr, mae per log, cross table)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="write the parameters with the fitted set and its validity envelope (robird params format); "
                        "refused (exit 4) when the fitted set fails a physical check, unless --force")
    p.add_argument("--force", action="store_true", help="write --out even when the fitted set fails a physical check")
    p.add_argument("--prior-scale", type=float, default=1.0, metavar="K",
                   help="multiply the prior's widths (around the start set) by K; 0: no prior (default 1)")
    p.add_argument("--no-airspeed", action="store_true",
                   help="ignore an airspeed column: fit against the GPS ground speed (with --wind: the GPS-only wind fit)")
    p.add_argument("--trimmed-start", action="store_true",
                   help="fly each segment from after the --trim instead of from its mode switch (the previous method)")

    _add_log_options(p)
    add_params_options(p)  # the fit starts from these (default here: the calibrated preset)
    p.set_defaults(func=_cmd_fit)
