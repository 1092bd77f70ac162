"""Shared by scripts/pump_budget.py, pump_radial.py, pump_shells.py, pump_torque.py and
pump_window.py: read a scene file and find its shaft body, read particle snapshots (failing with
a message that names the file), the mean and spread of a series, the [pump3d] impeller's
meridional passage, and whether a point lies in a section's slab."""

import math
import re
import struct
import sys
import tomllib


def fail(msg):
    sys.exit(f"error: {msg}")


def mean_sd(xs):
    """Mean and (population) standard deviation of the finite values of xs; NaN when none."""
    xs = [x for x in xs if math.isfinite(x)]
    if not xs:
        return math.nan, math.nan
    m = sum(xs) / len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / len(xs))


def load_scene(path):
    """The scene file as a table."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")


def shaft(scene, path, name):
    """(centre, unit axis) of the body `name`."""
    body = next((b for b in scene.get("bodies", []) if b.get("name") == name), None)
    if body is None:
        fail(f"{path}: no body named {name!r} (--shaft)")
    axis = body.get("axis", [0.0, 0.0, 1.0])
    n = sum(x * x for x in axis) ** 0.5
    return body.get("center", [0.0, 0.0, 0.0]), [x / n for x in axis]


def passage(p3):
    """The meridional passage of a [pump3d] impeller (solver/pump/src/pump3d.rs):
    (z of the hub shroud's wetted face, width(r)), the front shroud's face being at
    z_hub + width(r): b1 inside the eye, then linear from b1 at the eye to b2 at d2/2."""
    b1, b2, r_eye, r2 = p3["b1"], p3["b2"], 0.5 * p3["d_eye"], 0.5 * p3["d2"]

    def width(r):
        if r <= r_eye or r2 <= r_eye:
            return b1
        return b1 + (b2 - b1) * min((r - r_eye) / (r2 - r_eye), 1.0)

    return p3.get("center", [0.0, 0.0, 0.0])[2] - 0.5 * b2, width


def in_section_slab(section, pos, dp, dim):
    """Whether `pos` lies in the slab one spacing thick through a scene section of a `dim`-D
    scene: within half a spacing of its plane and inside its disc or rectangle, or, for a ring
    outline (the 2D eye), within half a spacing of the ring's radius about its centre in the
    x-y plane."""
    d = [pos[i] - section["center"][i] for i in range(3)]
    if section["outline"]["shape"] == "ring":
        return abs(math.hypot(d[0], d[1]) - section["outline"]["radius"]) < 0.5 * dp
    n = section["normal"]
    dn = sum(d[i] * n[i] for i in range(3))
    if abs(dn) >= 0.5 * dp:
        return False
    o = section["outline"]
    if o["shape"] == "rectangle":
        # As measure/sections.rs: u in the plane (in 2D the in-plane normal's perpendicular),
        # v = n x u; half_v counts only in 3D.
        two_d = dim == 2
        u = [-n[1], n[0], 0.0] if two_d else o["u"]
        lu = math.sqrt(sum(x * x for x in u))
        u = [x / lu for x in u]
        v = [n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]]
        a = abs(sum(d[i] * u[i] for i in range(3)))
        b = abs(sum(d[i] * v[i] for i in range(3)))
        return a <= o["half_u"] and (two_d or b <= o.get("half_v", 0.0))
    lat = math.sqrt(max(sum(x * x for x in d) - dn * dn, 0.0))
    return lat < o["radius"]


def read_snapshot(path, fields):
    """Point data of a binary legacy-VTK particle snapshot written by simulate: a dict with
    `points` and each named field (`velocity`, `force`: 3 per particle; `pressure`, `density`:
    floats; `kind`, `body`, `id`: ints), each a flat tuple in particle order."""
    try:
        data = open(path, "rb").read()
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    m = re.search(rb"\nPOINTS (\d+) float\n", data)
    if not m or b"BINARY" not in data[:200]:
        fail(f"{path}: not a binary legacy-VTK particle snapshot written by simulate")
    n = int(m.group(1))
    out = {"n": n, "points": struct.unpack(f">{3 * n}f", data[m.end():m.end() + 12 * n])}
    for name in fields:
        vector = name in ("velocity", "force")
        tag = (b"\nVECTORS " if vector else b"\nSCALARS ") + name.encode() + b" "
        f = re.search(re.escape(tag) + rb"[^\n]*\n(LOOKUP_TABLE default\n)?", data)
        if not f:
            fail(f"{path}: no {name} field (snapshots from builds before the force field was added have none)")
        k = 3 if vector else 1
        fmt = "i" if name in ("kind", "body", "id") else "f"
        out[name] = struct.unpack(f">{k * n}{fmt}", data[f.end():f.end() + 4 * k * n])
    return out
