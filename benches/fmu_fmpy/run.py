"""One co-simulation step of the controller FMU as an fmpy user drives it.

A step: set the 16 sensor Reals and the collision Boolean, `doStep`, get the
three outputs (the wheels and the angular velocity), all through fmpy's
`FMU2Slave` (ctypes). Baseline in the same run, interleaved: the same
instance and the same calls without `doStep`, which is what fmpy itself
costs; the ratio is how much the model adds to an fmpy user's step.

Usage: .venv/bin/python benches/fmu_fmpy/run.py [STEPS] [ROUNDS]
(after `cargo xtask fmu`, which builds dist/).
"""

import math
import pathlib
import shutil
import statistics
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = ROOT / "dist" / "OperantControllerKhepera.fmu"


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    sensors = [vr[f"proximity[{i}]"] for i in range(1, 9)] + [vr[f"light[{i}]"] for i in range(1, 9)]
    collision = [vr["collision"]]
    outputs = [vr["wheel_left"], vr["wheel_right"], vr["omega"]]
    unzipped = extract(str(FMU))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="bench",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    # Obstacles approaching on changing sides, a collision every 40 steps,
    # as the criterion benchmark `controller_step` feeds the controller.
    frames = []
    for k in range(400):
        side = (k // 40) % 2
        near = 1023.0 * ((k % 40) / 40.0)
        prox = [near if (i < 4) == (side == 0) else 20.0 for i in range(8)]
        light = [500.0 + 400.0 * math.sin(k / 50.0)] * 8
        frames.append((prox + light, k % 40 == 39))
    t = 0.0

    def loop(n, step):
        nonlocal t
        start = time.perf_counter()
        for k in range(n):
            values, hit = frames[k % len(frames)]
            fmu.setReal(sensors, values)
            fmu.setBoolean(collision, [hit])
            if step:
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.1)
                t += 0.1
            fmu.getReal(outputs)
        return (time.perf_counter() - start) / n * 1e6

    loop(2000, True)  # warm-up: the drives fire on CSs, as after training
    full, calls = [], []
    for _ in range(rounds):
        full.append(loop(steps, True))
        calls.append(loop(steps, False))
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)
    f, c = statistics.median(full), statistics.median(calls)
    print(f"fmpy step (set 17, doStep, get 3): {f:.2f} us median of {rounds} x {steps}")
    print(f"baseline, the same calls without doStep: {c:.2f} us")
    print(f"ratio {f / c:.2f}; the FMU's doStep {f - c:.2f} us of it")


if __name__ == "__main__":
    main()
