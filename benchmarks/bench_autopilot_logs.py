"""Reading a large DataFlash log: MB/s and peak memory, and the ratio to pymavlink's DFReader alone.

    python benchmarks/bench_autopilot_logs.py                 # a 60 min log (~250 MB), ~1-2 min
    python benchmarks/bench_autopilot_logs.py --minutes 10    # a quicker look
    python benchmarks/bench_autopilot_logs.py --imu-hz 1000   # the same hour, a bigger file (~480 MB)

It writes an hour of ArduPlane-like logging with :mod:`model.logs.dataflash_writer`: the messages a
flight model reads (ATT 25 Hz, GPS 10 Hz, BARO, CTUN, ARSP, BAT 10 Hz, XKF2, MODE), and the bulk
a real log carries beside them (two IMUs at 400 Hz, XKF1-XKF5 for two EKF cores at 25 Hz, RCIN,
RCOU, MAG). Each way runs in a fresh process that imports everything first, reads the file once (its peak
resident memory, ``VmHWM``, memory-mapped file pages included, over the memory after the imports)
and then again (the time without one-time costs such as loading the compiled walk from numba's cache):

* ``load_log``: what ``robird inspect`` does with the file (read, check, resample);
* ``DFReader``: pymavlink's DFReader on the whole file, asked for the same message types with
  ``recv_match`` (the reader's first stage on its own, without the pre-filter), no checks.

The figures go into the README's "Autopilot logs" section.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from model.logs.dataflash_writer import DataFlashWriter, MessageFormat  # noqa: E402
from model.logs.synth_autopilot import ARDUPLANE_FORMATS  # noqa: E402

_BULK = (
    MessageFormat(150, "IMU", "QBffffffIIfBBHH", tuple("TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz".split(","))),
    MessageFormat(151, "MAG", "QBhhhhhhhhhBI", tuple("TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S".split(","))),
    MessageFormat(152, "XKF3", "QBcccccccccccc", tuple("TimeUS,C,IVN,IVE,IVD,IPN,IPE,IPD,IMX,IMY,IMZ,IYAW,IVT,RErr".split(","))),
    MessageFormat(153, "XKF4", "QBcccccffHBIHb", tuple("TimeUS,C,SV,SP,SH,SM,SVT,errRP,OFN,OFE,FS,TS,SS,GPS".split(","))),
    MessageFormat(154, "XKF5", "QBBhhhcccCCfff", tuple("TimeUS,C,NI,FIX,FIY,AFI,HAGL,offset,RI,rng,Herr,eAng,eVel,ePos".split(","))),
)
_CHUNK_S = 30.0


def _columns(fmt: MessageFormat, t_us: np.ndarray, **values) -> dict[str, np.ndarray]:
    n = t_us.size
    out = {c: np.zeros(n) for c in fmt.columns}
    out["TimeUS"] = t_us
    out.update({k: np.broadcast_to(np.asarray(v, dtype=float), (n,)) for k, v in values.items()})
    return out


def write_big_log(path: Path, minutes: float, imu_hz: float = 400.0) -> float:
    """Write ``minutes`` of logging, the IMUs at ``imu_hz``, to ``path``; returns the seconds it took."""
    F = dict(ARDUPLANE_FORMATS)
    formats = [F[n] for n in ("PARM", "MSG", "MODE", "ATT", "GPS", "BARO", "CTUN", "ARSP", "BAT", "XKF1", "XKF2", "RCIN", "RCOU")]
    formats += list(_BULK)
    t0 = time.perf_counter()
    rng = np.random.default_rng(1)
    with open(path, "wb") as f:
        w = DataFlashWriter(f, formats)
        w.write({"MSG": {"TimeUS": [1e6], "Message": ["ArduPlane V4.5.7 (benchmark log)"]},
                 "MODE": {"TimeUS": [1.5e6], "Mode": [5], "ModeNum": [5], "Rsn": [1]}})
        duration = minutes * 60.0
        for c0 in np.arange(10.0, duration, _CHUNK_S):
            span = min(_CHUNK_S, duration - c0)

            def ts(rate: float) -> np.ndarray:
                return np.round((c0 + np.arange(0.0, span, 1.0 / rate)) * 1e6)

            def cycle(t_us: np.ndarray) -> np.ndarray:  # climb 40 s at 80 % throttle, glide 20 s
                return (t_us * 1e-6 % 60.0) < 40.0

            batch = {}
            for name, rate, inst in (("IMU", imu_hz, 2), ("MAG", 25.0, 1), ("XKF1", 25.0, 2), ("XKF3", 25.0, 2), ("XKF4", 25.0, 2),
                                     ("XKF5", 25.0, 2), ("RCIN", 25.0, 1), ("RCOU", 25.0, 1)):
                t = ts(rate)
                blocks = [_columns(F.get(name) or next(b for b in _BULK if b.name == name), t,
                                   **({"I": i} if name in ("IMU", "MAG") else {"C": i} if name.startswith("XKF") else {}))
                          for i in range(inst)]
                batch[name] = {k: np.concatenate([b[k] for b in blocks]) for k in blocks[0]}
                order = np.argsort(batch[name]["TimeUS"], kind="stable")
                batch[name] = {k: v[order] for k, v in batch[name].items()}
            t = ts(25.0)
            climb = cycle(t)
            batch["ATT"] = _columns(F["ATT"], t, Pitch=np.where(climb, 8.0, -3.0) + rng.normal(0, 0.5, t.size), Yaw=90.0)
            t10 = ts(10.0)
            climb10 = cycle(t10)
            alt = 60.0 + 20.0 * np.sin(2 * math.pi * t10 * 1e-6 / 60.0)
            batch["GPS"] = _columns(F["GPS"], t10, Status=3, GWk=2300, NSats=14, Lat=52.24, Lng=6.85, Spd=10.0 + rng.normal(0, 0.2, t10.size))
            batch["BARO"] = _columns(F["BARO"], t10, Alt=alt, Press=101000.0, Health=1)
            batch["CTUN"] = _columns(F["CTUN"], t10, ThO=np.where(climb10, 80.0, 0.0), As=11.0)
            batch["ARSP"] = _columns(F["ARSP"], t10, Airspeed=11.0 + rng.normal(0, 0.2, t10.size), H=1)
            batch["BAT"] = _columns(F["BAT"], t10, Volt=11.5, Curr=np.where(climb10, 10.0, 0.5))
            t25 = ts(25.0)
            batch["XKF2"] = _columns(F["XKF2"], np.repeat(t25, 2), C=np.tile([0.0, 1.0], t25.size), VWN=-2.0, VWE=1.0)
            w.write(batch)
    return time.perf_counter() - t0


_CHILD = r"""
import json, sys, time

def hwm_kB():  # peak resident memory of this process image (VmHWM starts afresh at exec, unlike ru_maxrss)
    status = open("/proc/self/status").read()
    return int(status.split("VmHWM:")[1].split()[0])

path, how = sys.argv[1], sys.argv[2]
# everything either way imports, imported before the clock and the memory baseline
import numpy, pandas, scipy.signal
from pymavlink import DFReader
from model.logs import load_log
import model.logs.dataflash_reader
model.logs.dataflash_reader.filter_dataflash  # the compiled walk: loaded from numba's cache, or compiled now
rss0 = hwm_kB()

def once():
    t = time.perf_counter()
    if how == "load_log":
        n = load_log(path).rows_read
    else:
        r = DFReader.DFReader_binary(path, zero_time_base=True)
        n = 0
        types = ["ATT", "GPS", "BARO", "CTUN", "ARSP", "BAT", "XKF2", "MODE", "MSG"]
        while r.recv_match(type=types, strict=True) is not None:
            n += 1
        r.close()
    return time.perf_counter() - t, n

first, n = once()
peak = hwm_kB()
second, _ = once()
print(json.dumps({"first_s": first, "second_s": second, "messages": n, "rss0_kB": rss0, "peak_kB": peak}))
"""


def measure(path: Path, how: str) -> dict:
    """One read in a fresh process, then the same read again; times [s], messages, and resident memory
    after the imports and at the first read's peak [kB]."""
    out = subprocess.run([sys.executable, "-c", _CHILD, str(path), how], capture_output=True, text=True, check=True,
                         cwd=str(Path(__file__).resolve().parents[1]))
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=60.0, help="length of the generated log (default 60)")
    ap.add_argument("--imu-hz", type=float, default=400.0, help="rate of the two IMUs, the bulk of the file (default 400)")
    ap.add_argument("--keep", metavar="PATH", default=None, help="write the log here and keep it")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.keep) if args.keep else Path(tmp) / "big.bin"
        wrote = write_big_log(path, args.minutes, args.imu_hz)
        mb = path.stat().st_size / 1e6
        print(f"log: {args.minutes:g} min, IMUs at {args.imu_hz:g} Hz, {mb:.0f} MB, written in {wrote:.1f} s")
        rows = {}
        for how in ("load_log", "DFReader"):
            r = measure(path, how)
            rows[how] = r
            print(f"  {how:<9} first read {r['first_s']:6.2f} s ({mb / r['first_s']:6.1f} MB/s), again {r['second_s']:6.2f} s "
                  f"({mb / r['second_s']:6.1f} MB/s); peak memory +{(r['peak_kB'] - r['rss0_kB']) / 1024:.0f} MB over the "
                  f"{r['rss0_kB'] / 1024:.0f} MB after imports; {r['messages']} messages")
        a, b = rows["load_log"], rows["DFReader"]
        print(f"  DFReader alone / load_log: time {b['second_s'] / a['second_s']:.1f}x, peak memory over imports "
              f"{(b['peak_kB'] - b['rss0_kB']) / max(a['peak_kB'] - a['rss0_kB'], 1):.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
