"""Shared by scripts/pump_budget.py and scripts/pump_shells.py: read a scene file and find
its shaft body, failing with a message that names the file."""

import sys
import tomllib


def fail(msg):
    sys.exit(f"error: {msg}")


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
