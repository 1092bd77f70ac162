#!/usr/bin/env python3
"""A pump run's performance over a time window, from its series CSV (Python 3.11+, stdlib only).

    python3 scripts/pump_window.py SCENE.toml SERIES.csv [SERIES.csv ...] --window T0 T1
        [--suction NAME] [--discharge NAME] [--shaft NAME] [--depth B] [--catalogue Q H P ETA]

For runs of `pumpsph simulate` (or of the node) on a pump scene: for each series, the mean
and standard deviation over the window's samples of the discharge and suction flange flows, the
pressure zones' fluxes, the head, the shaft torque and power, the hydraulic power and the
efficiency, with the same definitions as the solver's `measure::pump` (head from the flange
pressures, the flanges' mean normal velocities' heads and their elevation along gravity, G = 9.81 m/s^2 by
definition of head; shaft power -T omega; efficiency P_h / P_s), and the fluid count's
fall per 0.1 s over the window (least-squares slope over the window's samples, relative to
the mean count; negative when the loop fills) (a drain or a fill of the loop). Each sample's head and powers
are computed first and then averaged, as the study's pump case does. The last rows give the
errors against the catalogue point (default: pump.md's 143.03 m3/h, 33.865 m, 17.37 kW,
75.35 %) as in the pump study. A 2D scene's series are per metre of depth: its flows, torque
and powers are multiplied by `--depth` (the node's `plant.depth_2d`), as the node does.
"""

import argparse
import csv
import math
import sys

from pump_scene import fail, load_scene, mean_sd

G_HEAD = 9.81  # measure/pump.rs G_HEAD


def column(header, name, path):
    if name not in header:
        have = ", ".join(h for h in header if h != "time_s")
        fail(f"{path}: no column {name!r} (columns: {have})")
    return header.index(name)


def window_rows(path, t0, t1):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    if not rows:
        fail(f"{path}: empty")
    header, data = rows[0], rows[1:]
    ti = column(header, "time_s", path)
    try:
        data = [[float(x) for x in r] for r in data if r]
    except ValueError as e:
        fail(f"{path}: {e}")
    picked = [r for r in data if t0 <= r[ti] <= t1]
    if len(picked) < 2:
        last = data[-1][ti] if data else math.nan
        fail(f"{path}: {len(picked)} samples in the window {t0}-{t1} s (the series ends at {last:.4f} s)")
    return header, picked


def section(scene, path, name, dim):
    """A section's centre and area (m2; per metre of depth in 2D), as measure/sections.rs."""
    s = next((s for s in scene.get("sections", []) if s.get("name") == name), None)
    if s is None:
        fail(f"{path}: no [[sections]] named {name!r}")
    outline = s.get("outline", {})
    shape = outline.get("shape")
    if shape == "disc":
        area = 2.0 * outline["radius"] if dim == 2 else math.pi * outline["radius"] ** 2
    elif shape == "rectangle":
        area = 2.0 * outline["half_u"] if dim == 2 else 4.0 * outline["half_u"] * outline.get("half_v", 0.0)
    elif shape == "ring" and dim == 2:
        area = 2.0 * math.pi * outline["radius"]
    else:
        fail(f"{path}: section {name!r}: outline shape {shape!r} is not disc, rectangle or (2D) ring")
    return s["center"], area


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("series", nargs="+")
    ap.add_argument("--window", nargs=2, type=float, required=True, metavar=("T0", "T1"))
    ap.add_argument("--suction", default="suction")
    ap.add_argument("--discharge", default="discharge")
    ap.add_argument("--shaft", default="impeller")
    ap.add_argument("--depth", type=float, default=0.019,
                    help="2D only: depth (m) that the per-metre flows, torque and powers are multiplied by, "
                    "as the node's plant.depth_2d; default 0.019 (b2, launch_configs/node_pump_2d.toml)")
    ap.add_argument("--catalogue", nargs=4, type=float, default=[143.03, 33.865, 17.37, 75.35], metavar=("Q_M3H", "H_M", "P_KW", "ETA_PCT"))
    a = ap.parse_args()
    t0, t1 = a.window
    if not t1 > t0:
        fail(f"--window: T1 ({t1}) must be above T0 ({t0})")
    scene = load_scene(a.scene)
    rho0 = scene.get("physics", {}).get("rho0", 1000.0)
    g = scene.get("physics", {}).get("gravity", [0.0, 0.0, 0.0])
    gn = math.sqrt(sum(x * x for x in g))
    dim = scene.get("scene", {}).get("dimensions", 3)
    if dim == 2 and not a.depth > 0.0:
        fail(f"--depth must be > 0 (got {a.depth})")
    depth = a.depth if dim == 2 else 1.0
    (cs, area_s), (cd, area_d) = section(scene, a.scene, a.suction, dim), section(scene, a.scene, a.discharge, dim)
    # Elevation of the discharge above the suction flange, along -gravity.
    dz = -sum((cd[k] - cs[k]) * g[k] for k in range(3)) / gn if gn > 0 else 0.0
    rows = []
    for path in a.series:
        header, data = window_rows(path, t0, t1)
        c = lambda n: column(header, n, path)
        qd = c(f"section_{a.discharge}_flow_rate_m3_s")
        vdi, vsi = c(f"section_{a.discharge}_mean_velocity_m_s"), c(f"section_{a.suction}_mean_velocity_m_s")
        # Older trimmed series carry the suction's mean velocity but not its flow.
        qs_name = f"section_{a.suction}_flow_rate_m3_s"
        qs = header.index(qs_name) if qs_name in header else None
        pd, ps = c(f"section_{a.discharge}_pressure_Pa"), c(f"section_{a.suction}_pressure_Pa")
        tq, rpm = c(f"body_{a.shaft}_axial_torque_Nm"), c(f"body_{a.shaft}_rpm")
        zones = [h for h in header if h.startswith("zone_") and h.endswith("_flux_m3_s")]
        nf = header.index("fluid_particles") if "fluid_particles" in header else None
        per = {k: [] for k in ["q", "qs", "h", "t", "ps", "ph", "eta"] + zones}
        for r in data:
            q = r[qd] * depth
            omega = r[rpm] * math.pi / 30.0
            vd, vs = r[vdi], r[vsi]
            head = (r[pd] - r[ps]) / (rho0 * G_HEAD) + (vd * vd - vs * vs) / (2 * G_HEAD) + dz
            p_h = rho0 * G_HEAD * q * head
            p_s = -r[tq] * depth * omega
            per["q"].append(q * 3600)
            per["qs"].append((r[qs] if qs is not None else vs * area_s) * depth * 3600)
            per["h"].append(head)
            per["t"].append(r[tq] * depth)
            per["ps"].append(p_s / 1e3)
            per["ph"].append(p_h / 1e3)
            per["eta"].append(100 * p_h / p_s if p_s > 0 else math.nan)
            for z in zones:
                per[z].append(r[header.index(z)] * depth * 3600)
        stats = {k: mean_sd(v) for k, v in per.items()}
        if nf is not None:
            ti = header.index("time_s")
            # Least-squares slope of the fluid count over the window, relative to its mean.
            ts, ns = [r[ti] for r in data], [r[nf] for r in data]
            tm, nm = sum(ts) / len(ts), sum(ns) / len(ns)
            slope = sum((t - tm) * (n - nm) for t, n in zip(ts, ns)) / sum((t - tm) ** 2 for t in ts)
            drain = -100 * slope * 0.1 / nm
        else:
            drain = math.nan
        rows.append((path, len(data), stats, zones, drain))

    cq, ch, cp, ce = a.catalogue
    names = [("discharge flow m3/h", "q"), ("suction flow m3/h", "qs")]
    names += [(f"{z[5:-10]} zone flux m3/h", z) for z in rows[0][3]]
    names += [("head m", "h"), ("torque N m", "t"), ("shaft power kW", "ps"), ("hydraulic power kW", "ph"), ("efficiency %", "eta")]
    print(f"window {t0}-{t1} s; rho0 {rho0} kg/m3, discharge {dz:+.3f} m above suction"
          + (f"; 2D: flows, torque and powers x depth {depth} m" if dim == 2 else ""))
    print("| quantity | " + " | ".join(p for p, *_ in rows) + " |")
    print("|---|" + "---|" * len(rows))
    print("| samples | " + " | ".join(str(n) for _, n, *_ in rows) + " |")
    for label, k in names:
        cells = []
        for _, _, stats, _, _ in rows:
            m, s = stats.get(k, (math.nan, math.nan))
            cells.append(f"{m:.2f} ({s:.2f})")
        print(f"| {label} (sd) | " + " | ".join(cells) + " |")
    print("| fluid drain % per 0.1 s | " + " | ".join(f"{d:.2f}" for *_, d in rows) + " |")
    for label, k, ref in [("flow error %", "q", cq), ("head error %", "h", ch), ("shaft power error %", "ps", cp)]:
        print(f"| {label} | " + " | ".join(f"{100 * (st[k][0] - ref) / ref:+.1f}" for _, _, st, _, _ in rows) + " |")
    print("| efficiency error points | " + " | ".join(f"{st['eta'][0] - ce:+.1f}" for _, _, st, _, _ in rows) + " |")


if __name__ == "__main__":
    sys.exit(main())
