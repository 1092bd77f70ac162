#!/usr/bin/env python3
"""Flux-weighted budget of a pump from particle snapshots (Python 3.11+, stdlib only).

    python3 scripts/pump_shells.py SCENE.toml SNAPSHOT.vtk [SNAPSHOT.vtk ...] [--radii R0 R1 ...]

Reads the binary legacy-VTK snapshots that `simulate` writes (`output.snapshot_every`) and,
for the shaft body's axis (the scene's `impeller` body: centre and axis), sums over the fluid
particles in cylindrical shells one spacing thick (inner radii `--radii`, m; axial extent
`--half-height`, default 0.03 m about the centre):
  - the radial mass flux M = sum m c_r / dr (kg/s), and its outward and inward parts;
  - the angular momentum flux J = sum m r c_u c_r / dr (N m), which across a shell just
    outside the impeller equals the torque the blades give the throughflow;
  - the flux-weighted total head, sum m c_r (p_t - p_t,s) / dr / (M g), with
    p_t = p + rho0 |v|^2 / 2 and p_t,s the mean total pressure of the fluid in the suction
    section's slab (one spacing thick at the scene's suction section; for a ring section,
    the 2D pump's eye, the fluid within half a spacing of its radius);
  - the flux-weighted rothalpy head, the same sum of p + rho0 |w|^2 / 2 - rho0 u^2 / 2 - p_t,s
    with w the velocity relative to the impeller turning at `--rpm` (default 1450) and
    u = omega r. Inside the impeller, in a steady relative flow, this flux can only fall
    outward (by what is dissipated between two shells), which the volume means of
    scripts/pump_radial.py cannot show: they weight the jet and the wake alike;
and the same flux-weighted total head through the discharge section's slab. With `--volute
ANGLE ...` (degrees from the tongue, in the direction the spiral opens) it also cuts the
volute of the scene's [pump3d] table by half-planes through the shaft axis, one spacing thick
(between d2/2 and the spiral wall, same axial extent), and gives the throughflow there, its
flux-weighted r c_u and total and static heads, next to what the impeller delivered between
the tongue and that angle (the first shell's fluxes, outward or back, in that sector): a head
lost along the spiral wall shows as a section head that falls with the angle; a head lost as
the impeller's discharge mixes into the volute shows as a section head below the delivered
one from the first sections on. Particle
pressures carry WCSPH's acoustic noise (hundreds of kPa), so use several snapshots: the
sums are pooled over them. In a 2D scene the particles' mass is rho0 dp^2, so the mass, flow
and angular momentum fluxes are per metre of depth; the heads are not affected. The point taps of scripts/pump_budget.py give time means; these
give where the energy flux goes, which point means on one plane cannot.
"""

import argparse
import math

from pump_scene import fail, in_section_slab, load_scene, read_snapshot, shaft

G = 9.81  # the solver's G_HEAD (measure/pump.rs)


def read_vtk(path):
    """The fluid particles of a snapshot: (position, velocity, pressure) each."""
    d = read_snapshot(path, ("velocity", "pressure", "kind"))
    pts, vel, p, kind = d["points"], d["velocity"], d["pressure"], d["kind"]
    return [(pts[3 * i:3 * i + 3], vel[3 * i:3 * i + 3], p[i]) for i in range(d["n"]) if kind[i] == 0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("snapshots", nargs="+")
    ap.add_argument("--radii", nargs="+", type=float, help="inner radii of the shells (m); default from d2 of [pump3d]")
    ap.add_argument("--half-height", type=float, default=0.03, help="axial half-extent of the shells (m), default 0.03")
    ap.add_argument("--dp", type=float, help="particle spacing (m); default the scene's numerics.dp")
    ap.add_argument("--shaft", default="impeller")
    ap.add_argument("--rpm", type=float, default=1450.0, help="impeller speed at the snapshots (rpm) for the rothalpy, default 1450")
    ap.add_argument("--volute", nargs="+", type=float, metavar="ANGLE", help="volute cross-sections, degrees from the tongue (needs [pump3d])")
    a = ap.parse_args()
    scene = load_scene(a.scene)
    dp = a.dp or scene["numerics"]["dp"]
    rho0 = scene.get("physics", {}).get("rho0", 1000.0)
    dim = scene["scene"].get("dimensions", 3)
    mass = rho0 * dp ** dim
    omega = a.rpm * 2.0 * math.pi / 60.0
    c, ax = shaft(scene, a.scene, a.shaft)
    if [abs(round(x, 12)) for x in ax] != [0.0, 0.0, 1.0]:
        fail(f"{a.scene}: the shaft axis must be +-z for this script (is {ax})")
    sections = {s["name"]: s for s in scene.get("sections", [])}
    for need in ("suction", "discharge"):
        if need not in sections:
            fail(f"{a.scene}: no section named {need!r}")
    p3 = scene.get("pump3d", {})
    # d2 from [pump3d], else from a 2D impeller body's shape
    d2s = [sh["d2"] for b in scene.get("bodies", []) for sh in b.get("parts", []) if sh.get("kind") == "impeller2d"]
    d2 = p3.get("d2") or (d2s[0] if d2s else None)
    if d2 is None:
        fail(f"{a.scene}: no impeller diameter ([pump3d] d2 or an impeller2d shape's d2)")
    r2 = 0.5 * d2
    if a.volute:
        if not p3:
            fail(f"{a.scene}: --volute needs the scene's [pump3d] table (the spiral's geometry)")
        if any(not 0.0 < x < 360.0 for x in a.volute):
            fail(f"--volute: angles must lie in (0, 360) degrees from the tongue (got {a.volute})")
        tongue = math.radians(p3["tongue_deg"])
        spiral = lambda phi: 0.5 * p3["d3"] + (p3["tongue_thickness"] + p3["throat_width"]) * phi / (2.0 * math.pi)
    cuts = {x: [0.0] * 7 for x in (a.volute or [])}  # section M, J, energy, static energy; delivered M, J, energy
    radii = a.radii or [round(r2 - 0.02, 4), round(r2 - 0.01, 4), round(r2, 4), round(r2 + 0.005, 4), round(r2 + 0.012, 4)]

    shells = {r: [0.0] * 7 for r in radii}  # M, M_out, M_in, J, energy flux, count, rothalpy flux
    ref_pt, ref_n, dis_m, dis_e = 0.0, 0, 0.0, 0.0
    snaps = [read_vtk(s) for s in a.snapshots]
    for fluid in snaps:
        for pos, v, p in fluid:
            pt = p + 0.5 * rho0 * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
            if in_section_slab(sections["suction"], pos, dp, dim):
                ref_pt += pt
                ref_n += 1
    if ref_n == 0:
        fail("no fluid in the suction section's slab")
    ref_pt /= ref_n
    for fluid in snaps:
        for pos, v, p in fluid:
            pt = p + 0.5 * rho0 * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2) - ref_pt
            x, y, z = pos[0] - c[0], pos[1] - c[1], pos[2] - c[2]
            r = math.hypot(x, y)
            if abs(z) < a.half_height and r > 0:
                cr = (x * v[0] + y * v[1]) / r
                cu = (-y * v[0] + x * v[1]) / r
                u = omega * r
                # p + rho0 (|w|^2 - u^2) / 2 with |w|^2 = |c|^2 - 2 u c_u + u^2
                rothalpy = pt - rho0 * u * cu
                for r0, s in shells.items():
                    if r0 <= r < r0 + dp:
                        f = mass * cr / dp
                        s[0] += f
                        s[1 if cr > 0 else 2] += f
                        s[3] += f * r * cu
                        s[4] += f * pt
                        s[5] += 1
                        s[6] += f * rothalpy
                if cuts and r > r2:
                    phi = (math.atan2(y, x) - tongue) % (2.0 * math.pi)
                    for ang, cut in cuts.items():
                        if r2 <= r < r2 + dp and phi <= math.radians(ang):
                            f = mass * cr / dp
                            cut[4] += f
                            cut[5] += f * r * cu
                            cut[6] += f * pt
                        if abs(phi - math.radians(ang)) * r < 0.5 * dp and r < spiral(phi) + 0.5 * dp:
                            f = mass * cu / dp
                            cut[0] += f
                            cut[1] += f * r * cu
                            cut[2] += f * pt
                            cut[3] += f * (p - ref_pt)
            if in_section_slab(sections["discharge"], pos, dp, dim):
                un = sum(v[i] * sections["discharge"]["normal"][i] for i in range(3))
                dis_m += mass * un / dp
                dis_e += mass * un / dp * pt
    k = len(snaps)
    print(f"{k} snapshot(s), dp {dp} m; suction slab: {ref_n / k:.0f} particles per snapshot, mean total pressure {ref_pt / 1e3:.1f} kPa")
    print()
    head = lambda e, m: e / m / (rho0 * G) if m else float("nan")
    per = "" if dim == 3 else " per m"
    print(f"{a.rpm:g} rpm; {'3D' if dim == 3 else '2D: fluxes per metre of depth'}; d2/2 = {r2 * 1000:.1f} mm (the rothalpy means nothing outside it)")
    print()
    print(f"| shell r (mm) | particles | mass flux kg/s{per} (out / in) | flow m3/h{per} | angular momentum flux N m{per} | flux-weighted r c_u m2/s | flux-weighted total head m | flux-weighted rothalpy head m |")
    print("|---|---|---|---|---|---|---|---|")
    for r0, s in shells.items():
        m, mo, mi, j, e, n, ro = (x / k for x in s)
        print(f"| {r0 * 1000:.1f}-{(r0 + dp) * 1000:.1f} | {n:.0f} | {m:.1f} ({mo:.1f} / {mi:.1f}) | {m / rho0 * 3600:.0f} | {j:.1f} | "
              f"{j / m if m else float('nan'):.2f} | {head(e, m):.1f} | {head(ro, m) if r0 + dp <= r2 else float('nan'):.1f} |")
    if dis_m:
        print(f"| discharge section | - | {dis_m / k:.1f} | {dis_m / k / rho0 * 3600:.0f} | - | - | {head(dis_e, dis_m):.1f} | - |")
    if cuts:
        print()
        print(f"Volute sections (delivered: through the {r2 * 1000:.1f}-{(r2 + dp) * 1000:.1f} mm shell between the tongue and the section)")
        print()
        print("| angle from tongue | section flow m3/h | section r c_u m2/s | section total head m | section static head m | delivered flow m3/h | delivered r c_u m2/s | delivered total head m |")
        print("|---|---|---|---|---|---|---|---|")
        for ang, cut in cuts.items():
            m, j, e, es, dm, dj, de = (x / k for x in cut)
            print(f"| {ang:.0f} deg | {m / rho0 * 3600:.0f} | {j / m if m else float('nan'):.2f} | {head(e, m):.1f} | {head(es, m):.1f} | "
                  f"{dm / rho0 * 3600:.0f} | {dj / dm if dm else float('nan'):.2f} | {head(de, dm):.1f} |")


if __name__ == "__main__":
    main()
