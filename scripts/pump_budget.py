#!/usr/bin/env python3
"""Head budget along a pump's flow path from a run's series CSV (Python 3.11+, stdlib only).

    python3 scripts/pump_budget.py SCENE.toml SERIES.csv --window T0 T1 [--csv OUT.csv]

Reads the scene's pressure taps (probes named STATION_<suffix>, e.g. the eye, exit, volute,
throat and diffuser taps of launch_configs/pump/pump_3d.toml), its flange sections (suction,
discharge) and its shaft body (impeller), and prints, for each station in flow order, the
time- and tap-mean of the static pressure and of the total pressure p + rho |v|^2 / 2
(stationary frame) as heads above the suction flange's mean total pressure, with their spread
(standard deviation over the window's samples and the station's taps). For every station it
also gives the mean swirl c_u (velocity along the direction of rotation about the shaft axis),
the mean radial velocity c_r, and the angular momentum r c_u; the Euler head from the eye to
the impeller exit, omega (r c_u|exit - r c_u|eye) / g, stands next to the head the torque
implies, -T omega / (rho g Q). A total head that falls between two stations is lost there.
Tap means are point values weighted equally, not flux-weighted section means: read the
budget as where the losses are, to a few metres, not as a closed balance.
"""

import argparse
import csv
import math
import sys

from pump_scene import fail, load_scene, mean_sd, shaft

G = 9.81  # the solver's G_HEAD (measure/pump.rs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", help="the scene file the run used (tap positions, shaft axis, rho0)")
    ap.add_argument("series", help="the run's series CSV (simulate --out DIR writes DIR/series.csv)")
    ap.add_argument("--window", nargs=2, type=float, required=True, metavar=("T0", "T1"))
    ap.add_argument("--suction", default="suction", help="suction section name (default suction)")
    ap.add_argument("--discharge", default="discharge", help="discharge section name (default discharge)")
    ap.add_argument("--shaft", default="impeller", help="shaft body name (default impeller)")
    ap.add_argument("--csv", help="also write the station table as CSV")
    a = ap.parse_args()
    scene = load_scene(a.scene)
    rho = scene.get("physics", {}).get("rho0", 1000.0)
    centre, axis = shaft(scene, a.scene, a.shaft)
    taps = {p["name"]: p["point"] for p in scene.get("probes", [])}
    stations = {}
    for name in taps:
        stations.setdefault(name.rsplit("_", 1)[0], []).append(name)
    if not stations:
        fail(f"{a.scene}: no probes")

    try:
        with open(a.series, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{a.series}: {e.strerror}")
    if not rows:
        fail(f"{a.series}: no rows")
    cols = set(rows[0].keys())
    sp, sd = f"section_{a.suction}_", f"section_{a.discharge}_"
    need = [sp + "pressure_Pa", sp + "mean_velocity_m_s", sd + "pressure_Pa", sd + "mean_velocity_m_s",
            sd + "flow_rate_m3_s", f"body_{a.shaft}_axial_torque_Nm", f"body_{a.shaft}_rpm"]
    need += [f"probe_{t}_{q}" for t in taps for q in ("pressure_Pa", "vx_m_s", "vy_m_s", "vz_m_s")]
    missing = [c for c in need if c not in cols]
    if missing:
        fail(f"{a.series}: missing columns {', '.join(missing[:4])}{' ...' if len(missing) > 4 else ''} "
             f"(is it the series of {a.scene}?)")
    t0, t1 = a.window
    w = [{k: float(r[k]) for k in need} for r in rows if t0 <= float(r["time_s"]) <= t1]
    if len(w) < 2:
        fail(f"--window {t0} {t1}: {len(w)} samples of {a.series} fall inside "
             f"(its time runs {rows[0]['time_s']} to {rows[-1]['time_s']} s)")

    omega = mean_sd(r[f"body_{a.shaft}_rpm"] * math.pi / 30.0 for r in w)[0]
    sense = 1.0 if omega >= 0 else -1.0
    q = mean_sd(r[sd + "flow_rate_m3_s"] for r in w)[0]
    torque = mean_sd(r[f"body_{a.shaft}_axial_torque_Nm"] for r in w)[0]
    pt = lambda r, s: r[s + "pressure_Pa"] + 0.5 * rho * r[s + "mean_velocity_m_s"] ** 2
    pt_suction = mean_sd(pt(r, sp) for r in w)[0]
    to_head = lambda p: (p - pt_suction) / (rho * G)

    def frame(p):
        d = [p[i] - centre[i] for i in range(3)]
        along = sum(d[i] * axis[i] for i in range(3))
        radial = [d[i] - along * axis[i] for i in range(3)]
        r = math.sqrt(sum(x * x for x in radial))
        er = [x / r for x in radial] if r > 0 else [0.0, 0.0, 0.0]
        et = [axis[1] * er[2] - axis[2] * er[1], axis[2] * er[0] - axis[0] * er[2], axis[0] * er[1] - axis[1] * er[0]]
        return r, er, [sense * x for x in et]

    table = []
    table.append((f"{a.suction} flange", "section", mean_sd(r[sp + "pressure_Pa"] for r in w),
                  mean_sd(pt(r, sp) for r in w), None))
    momentum = {}
    for st, names in stations.items():
        ps, pts, cu, cr, rcu = [], [], [], [], []
        for t in names:
            r_t, er, et = frame(taps[t])
            for r in w:
                v = [r[f"probe_{t}_v{c}_m_s"] for c in "xyz"]
                p = r[f"probe_{t}_pressure_Pa"]
                ps.append(p)
                pts.append(p + 0.5 * rho * sum(x * x for x in v))
                u = sum(v[i] * et[i] for i in range(3))
                cu.append(u)
                cr.append(sum(v[i] * er[i] for i in range(3)))
                rcu.append(r_t * u)
        momentum[st] = mean_sd(rcu)[0]
        table.append((st, str(len(names)), mean_sd(ps), mean_sd(pts), (mean_sd(cu)[0], mean_sd(cr)[0], momentum[st])))
    table.append((f"{a.discharge} flange", "section", mean_sd(r[sd + "pressure_Pa"] for r in w),
                  mean_sd(pt(r, sd) for r in w), None))

    shaft_kw = -torque * omega / 1000.0
    print(f"window {t0}-{t1} s, {len(w)} samples: {omega * 30 / math.pi:.0f} rpm, flow {q * 3600:.1f} m3/h, "
          f"torque {torque:.1f} N m, shaft power {shaft_kw:.2f} kW")
    if q > 0:
        print(f"head the torque implies, -T omega / (rho g Q): {-torque * omega / (rho * G * q):.1f} m")
    if "eye" in momentum and "exit" in momentum:
        print(f"Euler head from the taps, omega (r c_u|exit - r c_u|eye) / g: "
              f"{omega * (momentum['exit'] - momentum['eye']) / G:.1f} m")
    print()
    print("| station | taps | static head m (sd) | total head m (sd) | c_u m/s | c_r m/s | r c_u m2/s |")
    print("|---|---|---|---|---|---|---|")
    out = []
    for name, n, (sm, ssd), (tm, tsd), kin in table:
        k = kin or (float("nan"),) * 3
        cells = [to_head(sm), ssd / (rho * G), to_head(tm), tsd / (rho * G), *k]
        out.append([name, n, *cells])
        kin_txt = " | ".join(f"{x:.2f}" for x in k) if kin else " - | - | - "
        print(f"| {name} | {n} | {cells[0]:.1f} ({cells[1]:.1f}) | {cells[2]:.1f} ({cells[3]:.1f}) | {kin_txt} |")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["station", "taps", "static_head_m", "static_sd_m", "total_head_m", "total_sd_m",
                         "c_u_m_s", "c_r_m_s", "r_c_u_m2_s"])
            for row in out:
                wr.writerow(row[:2] + [f"{x:.4f}" for x in row[2:]])


if __name__ == "__main__":
    main()
