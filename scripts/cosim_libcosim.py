#!/usr/bin/env python3
"""Co-simulation of Pantograph.fmu and Catenary.fmu in libcosim (libcosimpy): the run of
scripts/cosim.py, with the same parameters, step count, statistics and JSON keys.

Coupling: libcosim's fixed-step algorithm is Jacobi. Each communication step every slave
advances from the same point with the inputs transferred after the previous step (every Real
output to the Real input of the same name); the first step sees the outputs after
initialization, where libcosim exchanges the values too (the FMUs' equilibrium start).
`scripts/cosim.py --jacobi` and `contactline cosim --jacobi` run the same order. libcosim's
time is integer nanoseconds: the step must be a whole number of ns.

    python scripts/cosim_libcosim.py [--speed-kmh 300] [--step-s 0.001] [--start equilibrium|at-rest] [--fmus DIR] [--json]
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cosim import FMU_DIR, statistics, summary_line  # noqa: E402  (the filter and statistics of cosim.py)

from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402


def check(ok, what):
    if not ok:
        raise SystemExit(f"error: libcosim: {what} failed")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed-kmh", type=float, default=300.0)
    ap.add_argument("--step-s", type=float, default=1e-3)
    ap.add_argument("--fmus", default=FMU_DIR, help="directory holding Pantograph.fmu and Catenary.fmu")
    ap.add_argument("--start", choices=["equilibrium", "at-rest"], default="equilibrium")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    step_ns = round(a.step_s * 1e9)
    if step_ns <= 0 or abs(step_ns * 1e-9 - a.step_s) > 1e-15 * a.step_s:
        raise SystemExit(f"error: --step-s {a.step_s} is not a whole number of nanoseconds")
    for name in ("Pantograph", "Catenary"):
        if not os.path.isfile(os.path.join(a.fmus, name + ".fmu")):
            raise SystemExit(f"error: {os.path.join(a.fmus, name + '.fmu')} not found")

    uplift = 70.0 + 0.00097 * a.speed_kmh ** 2  # EN 50367
    h, v = a.step_s, a.speed_kmh / 3.6
    x0, x_end = 5.0, 548.0
    steps = int(np.floor((x_end - x0) / (v * h)))

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=step_ns)
    pan = ex.add_local_slave(CosimLocalSlave(fmu_path=os.path.join(a.fmus, "Pantograph.fmu"), instance_name="pantograph"))
    cat = ex.add_local_slave(CosimLocalSlave(fmu_path=os.path.join(a.fmus, "Catenary.fmu"), instance_name="catenary"))
    check(pan >= 0 and cat >= 0, "loading the FMUs")
    pv = {v.name.decode(): v.reference for v in ex.slave_variables(pan)}
    cv = {v.name.decode(): v.reference for v in ex.slave_variables(cat)}
    check(ex.real_initial_value(pan, pv["speed_kmh"], a.speed_kmh), "initial value speed_kmh (pantograph)")
    check(ex.real_initial_value(cat, cv["speed_kmh"], a.speed_kmh), "initial value speed_kmh (catenary)")
    for slave in (pan, cat):
        variables = pv if slave == pan else cv
        check(ex.string_initial_value(slave, variables["start"], a.start), "initial value start")
    # Every Real output to the Real input of the same name of the other FMU.
    kinds = {s: {v.name.decode(): (v.causality, v.type) for v in ex.slave_variables(s)} for s in (pan, cat)}
    for src, dst, sv, dv in ((pan, cat, pv, cv), (cat, pan, cv, pv)):
        for name, (causality, kind) in kinds[src].items():
            if causality == CosimVariableCausality.OUTPUT.value and kind == CosimVariableType.REAL.value \
                    and kinds[dst].get(name, (None, None))[0] == CosimVariableCausality.INPUT.value:
                check(ex.connect_real_variables(src, sv[name], dst, dv[name]) == 0, f"connecting {name}")
    # Every step's forces and position, recorded by a time-series observer inside libcosim.
    recorded = ["strip1_contact_force_n", "strip2_contact_force_n", "position_m"]
    series = CosimObserver.create_time_series(buffer_size=steps + 16)
    ex.add_observer(series)
    for name in recorded:
        check(series.start_time_series(cat, cv[name], CosimVariableType.REAL), f"observing {name}")
    last = CosimObserver.create_last_value()
    ex.add_observer(last)

    # libcosim initializes the slaves inside the first step (the Catenary FMU builds its modal
    # model there, seconds): that step is left out of the timing, as fmpy's and the Rust
    # master's timings leave out instantiation and initialization.
    check(ex.step(1), "initialization and the first step")
    wall0 = time.perf_counter()
    check(ex.step(steps - 1), f"stepping {steps - 1} steps")
    wall = time.perf_counter() - wall0

    cols = {}
    for name in recorded:
        _, step_numbers, values = series.time_series_real_samples(cat, cv[name], from_step=1, sample_count=steps)
        check(list(step_numbers) == list(range(1, steps + 1)), f"reading the samples of {name}")
        cols[name] = np.array(values)
    f = np.column_stack([cols["strip1_contact_force_n"], cols["strip2_contact_force_n"]])
    x = cols["position_m"]
    uplift_max = last.last_real_values(cat, [cv["max_support_uplift_m"]])[0]
    _, res = statistics(f, x, h, a.speed_kmh, uplift, uplift_max, steps, wall)
    res = dict(master="libcosimpy", coupling="jacobi", start=a.start, **res)
    res["real_time_factor"] = (steps - 1) * h / wall  # the timed steps only
    if a.json:
        print(json.dumps(res))
    else:
        print(summary_line("libcosim", res))


if __name__ == "__main__":
    main()
