#!/usr/bin/env python3
"""Where along the radius a pump loses head: rothalpy and total head by radius, from snapshots
(Python 3.11+, stdlib only).

    python3 scripts/pump_radial.py SCENE.toml SNAPSHOT.vtk [SNAPSHOT.vtk ...] [--rpm 1450]
        [--bin 0.005] [--rmax 0.25] [--axial]

Reads the binary legacy-VTK snapshots that `simulate` writes (`output.snapshot_every`) and
bins the fluid particles by radius about the scene's `impeller` body (shaft along +-z). In
each bin it gives the volume means (every particle counts alike) of
  - the static head (p - p_t,ref) / (rho0 g) and the total head (p + rho0 |c|^2 / 2 - p_t,ref)
    / (rho0 g), c the absolute velocity;
  - the rothalpy head (p + rho0 |w|^2 / 2 - rho0 u^2 / 2 - p_t,ref) / (rho0 g), w = c - u the
    velocity relative to the impeller and u = omega r: in a steady, loss-free relative flow it
    is constant along each streamline, so inside the impeller it can only fall, and where it
    falls is where the impeller loses head (outside the impeller it has no such meaning);
  - the swirl c_u, the radial velocity c_r and r c_u.
The reference p_t,ref is the mean total pressure in the suction section's slab (one spacing
thick; a disc section) or, when the suction section is a ring (the 2D pump's eye), of the
fluid within half a spacing of the ring's radius. In 3D only the meridional passage counts
inside d2/2 (between the hub face and the front shroud's, from the scene's [pump3d] table) and
only the volute's width outside it, so the suction pipe and the eye above the impeller are
left out; the 2D scene counts all fluid. With --axial, the bins outside d2/2 up to 40 mm beyond
it are split by |z - centre| into 5 mm bands, which separates the impeller's discharge jet
from the slow fluid beside the shroud rims.

Volume means are not flux means: a bin's total head weights the jet and the wake alike, so
these profiles locate losses (a step in the rothalpy or the total head) rather than close a
budget (scripts/pump_shells.py gives flux-weighted shells; with `shifting.continuity` the
particles' velocity is not their transport there). Particle pressures carry WCSPH's acoustic
noise, so pool several snapshots.
"""

import argparse
import math

from pump_scene import fail, in_section_slab, load_scene, passage, read_snapshot, shaft

G = 9.81  # the solver's G_HEAD (measure/pump.rs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("snapshots", nargs="+")
    ap.add_argument("--rpm", type=float, default=1450.0, help="impeller speed at the snapshots (rpm), default 1450")
    ap.add_argument("--bin", type=float, default=0.005, help="radial bin width (m), default 0.005")
    ap.add_argument("--rmax", type=float, default=0.25, help="outermost radius (m), default 0.25")
    ap.add_argument("--axial", action="store_true", help="split the bins just outside d2/2 by |z| (3D)")
    ap.add_argument("--shaft", default="impeller")
    a = ap.parse_args()
    if not a.bin > 0.0 or not a.rmax > a.bin:
        fail(f"--bin must be > 0 and --rmax above it (got {a.bin}, {a.rmax})")
    scene = load_scene(a.scene)
    dp = scene["numerics"]["dp"]
    rho0 = scene.get("physics", {}).get("rho0", 1000.0)
    three_d = scene["scene"].get("dimensions", 3) == 3
    c, ax = shaft(scene, a.scene, a.shaft)
    if [abs(round(x, 12)) for x in ax] != [0.0, 0.0, 1.0]:
        fail(f"{a.scene}: the shaft axis must be +-z for this script (is {ax})")
    suction = next((s for s in scene.get("sections", []) if s["name"] == "suction"), None)
    if suction is None:
        fail(f"{a.scene}: no section named 'suction'")
    omega = a.rpm * 2.0 * math.pi / 60.0
    p3 = scene.get("pump3d")
    if three_d and not p3:
        fail(f"{a.scene}: a 3D scene needs its [pump3d] table (the passage's walls)")
    if three_d:
        r2, half_volute = 0.5 * p3["d2"], 0.5 * p3["volute_width"]
        z_hub, width = passage(p3)
        z_mid = z_hub + 0.5 * p3["b2"]

        def counted(r, z):
            if r >= r2:
                return abs(z - z_mid) <= half_volute
            return z_hub < z < z_hub + width(r)
    else:
        r2 = None

        def counted(r, z):
            return True

    nbins = int(a.rmax / a.bin)
    acc = {}  # key -> [count, p, p_total, p_rothalpy, c_u, c_r, r c_u]
    ref, nref = 0.0, 0
    for path in a.snapshots:
        d = read_snapshot(path, ("velocity", "pressure", "kind"))
        pts, vel, pr, kind = d["points"], d["velocity"], d["pressure"], d["kind"]
        for i in range(d["n"]):
            if kind[i] != 0:
                continue
            pos, v, p = pts[3 * i:3 * i + 3], vel[3 * i:3 * i + 3], pr[i]
            c2 = v[0] ** 2 + v[1] ** 2 + v[2] ** 2
            if in_section_slab(suction, pos, dp, 3 if three_d else 2):
                ref += p + 0.5 * rho0 * c2
                nref += 1
            x, y, z = pos[0] - c[0], pos[1] - c[1], pos[2] - c[2]
            r = math.hypot(x, y)
            k = int(r / a.bin)
            if r == 0.0 or k >= nbins or not counted(r, pos[2]):
                continue
            cr = (x * v[0] + y * v[1]) / r
            cu = (-y * v[0] + x * v[1]) / r
            u = omega * r
            w2 = c2 - 2.0 * u * cu + u * u
            keys = [(k, None)]
            if a.axial and three_d and r2 <= r < r2 + 0.04:
                keys.append((k, min(int(abs(z) / 0.005), 9)))
            for key in keys:
                s = acc.setdefault(key, [0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
                s[0] += 1
                s[1] += p
                s[2] += p + 0.5 * rho0 * c2
                s[3] += p + 0.5 * rho0 * (w2 - u * u)
                s[4] += cu
                s[5] += cr
                s[6] += r * cu
    if nref == 0:
        fail("no fluid in the suction reference (section slab or ring)")
    ref /= nref
    head = lambda x, n: (x / n - ref) / (rho0 * G)
    print(f"{len(a.snapshots)} snapshot(s), dp {dp} m, {a.rpm:g} rpm; reference total pressure "
          f"{ref / 1e3:.1f} kPa ({nref} samples){'' if r2 is None else f'; d2/2 = {r2 * 1000:.1f} mm'}")
    print()
    print("| r (mm) | band | particles | static head m | total head m | rothalpy head m | c_u m/s | c_r m/s | r c_u m2/s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key in sorted(acc, key=lambda kz: (kz[0], -1 if kz[1] is None else kz[1])):
        n, sp, st, si, scu, scr, src = acc[key]
        k, band = key
        inside = r2 is None or (k + 1) * a.bin <= r2
        band_s = "all" if band is None else f"{band * 5}-{band * 5 + 5} mm"
        roth = f"{head(si, n):.2f}" if inside else "-"
        print(f"| {(k + 0.5) * a.bin * 1000:.1f} | {band_s} | {n} | {head(sp, n):.2f} | {head(st, n):.2f} | {roth} | "
              f"{scu / n:.2f} | {scr / n:.2f} | {src / n:.3f} |")


if __name__ == "__main__":
    main()
