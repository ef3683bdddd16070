"""SPlisHSPlasH (pysplishsplash from PyPI) on the benchmark dam break of `sph-benches`.

The scene of `benches/src/lib.rs`: a 0.4 x 0.4 x 0.6 m column at the corner of a
1.6 x 0.4 x 0.8 m tank, `across` particles over the column width (spacing s = 0.4 / across,
SPlisHSPlasH's particle radius s / 2, so its support 4 r = 2 s is ours), cubic spline,
gravity -z, rest density 1000. Every setting that differs from ours is printed and listed in
README.md. Usage (run.sh sets up the environment):

    python dam_break.py ACROSS STEPS WARMUP

SPlisHSPlasH's WCSPH (Becker & Teschner 2007) with our Tait stiffness and a fixed step of
1e-4 s (about our CFL step at 120k particles). Each step is timed from a callback that `run`
calls after every step (wall time between two callbacks), after WARMUP steps; it prints the
min / median / mean ms per step, the mean step size and where the fluid is (a sanity check
that the column neither exploded nor fell through the floor).
"""

import json
import math
import os
import shutil
import statistics
import sys
import tempfile
import time

import pysplishsplash as sph

WIDTH, HEIGHT = 0.4, 0.6
TANK = (1.6, 0.4, 0.8)
G = 9.81


def scene(across: int) -> dict:
    s = WIDTH / across
    # Cells per axis as our lattice counts them (`SimulationBuilder::lattice`).
    n = [math.floor(length / s + 1e-9) for length in (WIDTH, WIDTH, HEIGHT)]
    c0 = 10.0 * math.sqrt(2.0 * G * HEIGHT)
    gamma = 7.0
    config = {
        "particleRadius": 0.5 * s,
        # Becker & Teschner 2007 weakly compressible SPH at a fixed step.
        "simulationMethod": 0,
        "timeStepSize": 1.0e-4,
        "cflMethod": 0,
        # p = B ((rho / rho0)^gamma - 1) with B = rho0 c0^2 / gamma: our Tait equation.
        "WCSPH": {"stiffness": 1000.0 * c0 * c0 / gamma, "exponent": gamma},
        # Cubic spline for the values and the gradients.
        "kernel": 0,
        "gradKernel": 0,
        # Akinci et al. 2012: one layer of boundary particles sampled on the tank's faces.
        "boundaryHandlingMethod": 0,
        "gravitation": [0.0, 0.0, -G],
        "numberOfStepsPerRenderUpdate": 1,
        "enableVTKExport": False,
        "enablePartioExport": False,
        "enableStateExport": False,
        "dataExportFPS": 0,
    }
    return {
        "Configuration": config,
        "Materials": [
            {
                "id": "Fluid",
                "density0": 1000.0,
                # Standard (Monaghan-type) viscosity, a small value: our dam break runs
                # Monaghan's artificial viscosity 0.05; both are one term per pair.
                "viscosityMethod": 1,
                "viscosity": 0.01,
            }
        ],
        "RigidBodies": [
            {
                "geometryFile": "UnitBox.obj",
                # The box's faces at -s/2 and TANK + s/2: where our first wall layer is,
                # one spacing from the fluid's outer layer (on the tank's own faces, s/2
                # from it, the walls' density blew the column through the floor).
                "translation": [0.5 * t for t in TANK],
                "scale": [t + s for t in TANK],
                "isDynamic": False,
                "isWall": True,
                "mapInvert": True,
                "color": [0.1, 0.4, 0.6, 1.0],
            }
        ],
        "FluidBlocks": [
            # SPlisHSPlasH puts its first particle one diameter past `start` and fills the
            # block (read back: from -s/2 to n s, n particles at (i + 1/2) s per axis, our
            # lattice's cells).
            {"denseMode": 0, "start": [-0.5 * s] * 3, "end": [k * s for k in n]}
        ],
    }


def main() -> None:
    args = sys.argv[1:]
    across = int(args[0]) if args else 43
    steps = int(args[1]) if len(args) > 1 else 30
    warmup = int(args[2]) if len(args) > 2 else 3
    models = os.path.join(os.path.dirname(sys.executable), "data", "models")
    work = tempfile.mkdtemp(prefix="splishsplash_dam_break_")
    # The mesh beside the scene file, named relative to it (an absolute path crashed 2.19).
    shutil.copy(os.path.join(models, "UnitBox.obj"), work)
    path = os.path.join(work, "dam_break.json")
    with open(path, "w") as f:
        json.dump(scene(across), f, indent=1)

    base = sph.Exec.SimulatorBase()
    base.init(["SPlisHSPlasH", "--no-gui", "--output-dir", work, path], "SPlisHSPlasH")
    # `run` initialises the boundary and steps until STOP_AT; a callback after every step
    # takes the time, and stops the run once WARMUP + STEPS steps are done.
    stamps, sim_times, counts = [], [], {}

    def after_step():
        if len(stamps) > warmup + steps:
            return  # the step `run` takes after STOP_AT was set
        stamps.append(time.perf_counter())
        tm = sph.TimeManager.getCurrent()
        sim_times.append(tm.getTime())
        if len(stamps) == 1:
            sim = sph.Simulation.getCurrent()
            counts["fluid"] = sim.getFluidModel(0).numActiveParticles()
            counts["boundary"] = sum(
                sim.getBoundaryModel(i).numberOfParticles()
                for i in range(sim.numberOfBoundaryModels())
            )
        if len(stamps) == warmup + steps + 1:
            fluid = sph.Simulation.getCurrent().getFluidModel(0)
            counts["z"] = [fluid.getPosition(i)[2] for i in range(counts["fluid"])]
            base.setValueFloat(base.STOP_AT, tm.getTime())

    base.setTimeStepCB(after_step)
    base.setValueFloat(base.STOP_AT, 1.0e6)
    base.run()
    times = [1e3 * (b - a) for a, b in zip(stamps[warmup:], stamps[warmup + 1 :])]
    simulated = sim_times[-1] - sim_times[warmup]
    n, nb, zs = counts["fluid"], counts["boundary"], counts["z"]
    finite = all(math.isfinite(z) for z in zs)
    print(
        f"splishsplash wcsph across {across} fluid {n} boundary {nb} "
        f"threads {os.environ.get('OMP_NUM_THREADS', 'all')} steps {steps} after {warmup} "
        f"ms/step min {min(times):.3f} median {statistics.median(times):.3f} "
        f"mean {statistics.fmean(times):.3f} mean_dt {simulated / steps:.3e} "
        f"ms_per_simulated_s {sum(times) / simulated:.1f} "
        f"z min {min(zs):.4f} mean {statistics.fmean(zs):.4f} max {max(zs):.4f} finite {finite}"
    )
    if not finite:
        sys.exit("a fluid position is not finite")


if __name__ == "__main__":
    main()
