#!/usr/bin/env python3
"""Where the shaft torque of a parametric 3D pump comes from: the fluid's torque on the
impeller split by part (hub shroud, front shroud, blades) and by radius, from particle
snapshots.

Usage: scripts/pump_torque.py SCENE SNAPSHOT.vtk [SNAPSHOT.vtk ...] [--shaft impeller] [--dp DP]

The snapshots (binary VTK from `pumpsph simulate`, `output.snapshot_every`) carry the fluid's
load on every boundary particle in the step before (`force`). The impeller's particles are
those of the shaft body (by its place among the scene's [[bodies]]); each is classified with
the scene's [pump3d] meridional geometry (solver/pump/src/pump3d.rs): below the hub
shroud's wetted face `z_hub = center.z - b2/2` it is the hub shroud, above `z_hub + b(r)` the
front shroud (`b` linear from b1 at the eye to b2 at d2/2), between them a blade. A blade's
torque is pressure on its faces, the work that turns the throughflow; a shroud's is the wall
drag of the particle wall on the passage flow (with `side_gap = 0` no side chambers exist, so
no disc friction). The table is the mean over the snapshots, in N m about the shaft axis
(fluid on impeller: negative when pumping).
"""

import argparse
import math

from pump_scene import fail, load_scene, passage, read_snapshot, shaft


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("snapshots", nargs="+")
    ap.add_argument("--shaft", default="impeller")
    ap.add_argument("--dp", type=float, help="particle spacing (m); default the scene's numerics.dp (for the radius bins)")
    a = ap.parse_args()
    scene = load_scene(a.scene)
    p3 = scene.get("pump3d")
    if p3 is None:
        fail(f"{a.scene}: no [pump3d] table (this script reads the parametric pump's geometry)")
    dp = a.dp or scene["numerics"]["dp"]
    c, ax = shaft(scene, a.scene, a.shaft)
    if [abs(round(x, 12)) for x in ax] != [0.0, 0.0, 1.0]:
        fail(f"{a.scene}: the shaft axis must be +-z for this script (is {ax})")
    body = [b.get("name") for b in scene.get("bodies", [])].index(a.shaft)
    r_eye, r2 = 0.5 * p3["d_eye"], 0.5 * p3["d2"]
    z_hub, width = passage(p3)

    parts = ("hub shroud", "front shroud", "blades")
    bins = [0.0, r_eye, 0.5 * (r_eye + r2), r2 - 2.0 * dp, r2 + dp]
    total = {p: [0.0] * (len(bins) - 1) for p in parts}
    counts = {p: 0 for p in parts}
    k = len(a.snapshots)
    for path in a.snapshots:
        d = read_snapshot(path, ("body", "force"))
        pts, force, bodies = d["points"], d["force"], d["body"]
        found = 0
        for i in range(d["n"]):
            if bodies[i] != body:
                continue
            found += 1
            x, y, z = pts[3 * i] - c[0], pts[3 * i + 1] - c[1], pts[3 * i + 2]
            fx, fy = force[3 * i], force[3 * i + 1]
            t = x * fy - y * fx
            r = math.hypot(x, y)
            zl = z - z_hub
            part = "hub shroud" if zl < 0.0 else "front shroud" if zl > width(r) else "blades"
            counts[part] += 1
            for j in range(len(bins) - 1):
                if bins[j] <= r < bins[j + 1] or (j == len(bins) - 2 and r >= bins[j]):
                    total[part][j] += t
                    break
        if found == 0:
            fail(f"{path}: no particles of body {a.shaft!r} (body index {body})")
    grand = sum(sum(v) for v in total.values()) / k
    print(f"{k} snapshot(s); torque of the fluid on {a.shaft!r} about the shaft axis: {grand:.1f} N m")
    print()
    heads = [f"r {bins[j] * 1000:.0f}-{bins[j + 1] * 1000:.0f} mm" if j < len(bins) - 2 else f"r > {bins[j] * 1000:.0f} mm" for j in range(len(bins) - 1)]
    print("| part | particles | " + " | ".join(heads) + " | total N m | share |")
    print("|---|---|" + "---|" * (len(heads) + 2))
    for p in parts:
        row = [v / k for v in total[p]]
        s = sum(row)
        print(f"| {p} | {counts[p] // k} | " + " | ".join(f"{v:.1f}" for v in row) + f" | {s:.1f} | {100 * s / grand if grand else float('nan'):.0f} % |")


if __name__ == "__main__":
    main()
