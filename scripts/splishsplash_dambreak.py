#!/usr/bin/env python3
"""The 3D dam break of launch_configs/benchmark/dambreak_3d_dfsph.toml run with SPlisHSPlasH's
DFSPH (pip install pysplishsplash), or our run's snapshots read back, on one machine: the
surge front at 0.2, 0.3 and 0.4 s and the cost in simulated seconds per wall hour.

    LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0 scripts/splishsplash_dambreak.py
    scripts/splishsplash_dambreak.py --ours out/dambreak_3d_dfsph --wall-s SECONDS [--sim-s T]

The front is the 99.9th percentile of the fluid particles' x (the surge direction), so that a
few spray particles do not set it. Both codes: tank 1.6 x 0.61 x 0.75 m, water
0.4 x 0.61 x 0.3 m, particle spacing 9 mm, laminar ("standard") viscosity 1e-3 m^2/s, 0.1 %
density and divergence tolerances, steps at most 2 ms (SPlisHSPlasH's default 5 ms cap blew
up on this scene). SPlisHSPlasH is y-up: its y is our z.
"""
import argparse, glob, json, os, re, struct, sys, tempfile, time

TIMES = (0.2, 0.3, 0.4)
DP = 0.009


def front(xs):
    xs = sorted(xs)
    return float(xs[min(len(xs) - 1, int(0.999 * (len(xs) - 1)))])


def read_vtk(path):
    """(time, x of the fluid particles) from one of our legacy binary VTK snapshots."""
    data = open(path, "rb").read()
    t = float(re.search(rb"t=([0-9.eE+-]+)", data).group(1))
    m = re.search(rb"POINTS (\d+) float\n", data)
    n = int(m.group(1))
    pts = struct.unpack(">%df" % (3 * n), data[m.end():m.end() + 12 * n])
    k = re.search(rb"SCALARS kind int 1\nLOOKUP_TABLE default\n", data)
    kinds = struct.unpack(">%di" % n, data[k.end():k.end() + 4 * n])
    return t, [pts[3 * i] for i in range(n) if kinds[i] == 0]


def ours(d, wall_s, sim_s):
    out = {}
    for f in sorted(glob.glob(os.path.join(d, "snapshot_*.vtk"))):
        t, xs = read_vtk(f)
        for want in TIMES:
            if abs(t - want) < 0.01:
                out[want] = front(xs)
    return {"code": "pumpsph", "front_m": {str(k): round(v, 4) for k, v in sorted(out.items())},
            "wall_s": wall_s, "sim_s": sim_s, "sim_seconds_per_wall_hour": round(sim_s / wall_s * 3600, 2) if wall_s else None}


def splish(dp):
    import pysplishsplash as sph
    r = dp / 2
    scene = {
        "Configuration": {
            "particleRadius": r, "simulationMethod": 4, "gravitation": [0, -9.81, 0],
            "timeStepSize": 0.001, "cflMethod": 1, "cflFactor": 0.5, "cflMaxTimeStepSize": 0.002,
            "stopAt": 0.5, "boundaryHandlingMethod": 2, "enableVTKExport": False,
            "DFSPH": {"minIterations": 2, "maxIterations": 100, "maxError": 0.1,
                      "maxIterationsV": 100, "maxErrorV": 0.1, "enableDivergenceSolver": True},
        },
        "Materials": [{"id": "Fluid", "density0": 1000, "viscosityMethod": 1, "viscosity": 1e-3}],
        "RigidBodies": [{
            "geometryFile": os.path.join(os.path.dirname(sys.executable), "data", "models", "UnitBox.obj"),
            "translation": [0.8, 0.375, 0.305], "scale": [1.6, 0.75, 0.61],
            "isDynamic": False, "isWall": True, "mapInvert": True, "mapThickness": 0.0,
            "mapResolution": [80, 40, 30]}],
        "FluidBlocks": [{"denseMode": 0, "start": [0.0, 0.0, 0.0], "end": [0.396, 0.297, 0.612]}],
    }
    tmp = tempfile.mkdtemp(prefix="splish-dambreak-")
    path = os.path.join(tmp, "dambreak.json")
    json.dump(scene, open(path, "w"))
    base = sph.Exec.SimulatorBase()
    base.init(useGui=False, outputDir=tmp, sceneFile=path)
    fronts, state = {}, {"steps": 0, "read_s": 0.0, "pending": list(TIMES)}

    def each_step():
        sim = sph.Simulation.getCurrent()
        fluid = sim.getFluidModel(0)
        t = sph.TimeManager.getCurrent().getTime()
        state["steps"] += 1
        while state["pending"] and t >= state["pending"][0]:
            lap = time.perf_counter()
            n = fluid.numActiveParticles()
            fronts[state["pending"].pop(0)] = front([fluid.getPosition(i)[0] for i in range(n)])
            state["n"] = n
            state["read_s"] += time.perf_counter() - lap  # not the solver's time

    base.setTimeStepCB(each_step)
    base.initSimulation()
    t0 = time.perf_counter()
    base.runSimulation()
    wall = time.perf_counter() - t0 - state["read_s"]
    n, steps = state.get("n", 0), state["steps"]
    base.cleanup()
    return {"code": "SPlisHSPlasH DFSPH", "particles": n, "steps": steps,
            "front_m": {str(k): round(v, 4) for k, v in sorted(fronts.items())},
            "wall_s": round(wall, 2), "sim_seconds_per_wall_hour": round(0.5 / wall * 3600, 2)}


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--ours", help="our run's output folder (snapshots every 0.1 s)")
    a.add_argument("--wall-s", type=float, help="our run's wall time (s)")
    a.add_argument("--sim-s", type=float, default=0.5, help="simulated time our run reached (s)")
    a.add_argument("--dp", type=float, default=DP, help="particle spacing (m), default 0.009")
    o = a.parse_args()
    print(json.dumps(ours(o.ours, o.wall_s, o.sim_s) if o.ours else splish(o.dp)))


if __name__ == "__main__":
    main()
