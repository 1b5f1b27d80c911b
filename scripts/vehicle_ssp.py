#!/usr/bin/env python3
"""The vehicle system's SSP file run by the masters that read SSP themselves: libcosim
(libcosimpy, default) or fmpy's SSP support (--fmpy), with the statistics of scripts/vehicle.py.

The system is car bodies (TrainBody.fmu) under one ContactLine.fmu, which solves the stiff
pantograph-catenary contact inside; the masters couple only the roofs.

libcosim reads the .ssp (or the .ssd): components, parameter bindings, connections and the
default experiment's fixed-step algorithm; it initializes the FMUs passing the connected
outputs to the inputs, then steps Jacobi-style (every FMU from the same point with the others'
outputs of the last step) on a whole-nanosecond clock. `scripts/vehicle.py --jacobi --ns-clock`
runs the same order and clock; --step-s runs libcosim at another base step.

fmpy's `fmpy.ssp.simulation.simulate_ssp` (fmpy 0.3.32) reads and validates the .ssp (zip
only) and its connections, but applies no parameter bindings of the SSD (they are passed here as
its `parameter_set`) and sets no String variables (the system binds none), starts every
connected input at 0 (so each car starts unloaded and sags under its pantograph's roof force in
the first steps) and steps all components one after the other with the values of the last step.

    python scripts/vehicle_ssp.py [--ssp FILE] [--step-s H] [--fmpy] [--json]
"""
import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cosim import lowpass_20hz  # noqa: E402
from vehicle import SPAN_M, STATS_SPANS, TARGET, read_system, stats  # noqa: E402


def check(ok, what):
    if not ok:
        raise SystemExit(f"error: libcosim: {what} failed")


def system_facts(path):
    """Name of the contact line, speed, pantograph offsets, stop time and step of the system."""
    comps, stop, h, tmp = read_system(path)
    (cl,) = [c for c in comps.values() if c.model == "ContactLine"]
    speed = float(cl.params.get("speed_kmh", ("Real", "300"))[1])
    npan = int(cl.params.get("pantograph_count", ("Integer", "1"))[1])
    spacing = float(cl.params.get("spacing_m", ("Real", "200"))[1])
    behind = [k * spacing for k in range(npan)]
    if tmp:
        import shutil
        shutil.rmtree(tmp, ignore_errors=True)
    return cl.name, speed, behind, stop, h


def result(master, coupling, x, f, h, speed, behind, steps, wall):
    tail = behind[-1]
    a0, a1 = (STATS_SPANS[0] - 1) * SPAN_M, STATS_SPANS[1] * SPAN_M
    per = []
    for k in range(len(behind)):
        filt = lowpass_20hz(f[k], h)
        ahead = tail - behind[k]
        per.append(dict(pantograph=k + 1, behind_m=behind[k], **stats(f[k], filt, x[k], a0 + ahead, a1 + ahead)))
    return dict(master=master, coupling=coupling, speed_kmh=speed, spacing_m=tail, pantographs=per, simulated_s=steps * h,
                wall_s=wall, real_time_factor=steps * h / wall, dt_s=h, steps=steps)


def run_libcosim(path, step_s):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    cl_name, speed, behind, stop, h = system_facts(path)
    if step_s:
        h = step_s
    step_ns = round(h * 1e9)
    steps = int(round(stop / h))
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(path, step_size=step_ns) if step_s else CosimExecution.from_ssp_file(path)
    cl = ex.slave_index_from_instance_name(cl_name)
    check(cl >= 0, "finding the contact line")
    cv = {v.name.decode(): v.reference for v in ex.slave_variables(cl)}
    names = [[f"pantograph{k}_position_m", f"pantograph{k}_contact_force_n"] for k in range(1, len(behind) + 1)]
    series = CosimObserver.create_time_series(buffer_size=steps + 16)
    ex.add_observer(series)
    for group in names:
        for n in group:
            check(series.start_time_series(cl, cv[n], CosimVariableType.REAL), f"observing {n}")
    # libcosim initializes the FMUs inside its first step (the contact line builds its modal model
    # there): that step is left out of the timing, as in scripts/cosim_libcosim.py.
    check(ex.step(1), "initialization and the first step")
    wall0 = time.perf_counter()
    check(ex.step(steps - 1), f"stepping {steps - 1} steps")
    wall = time.perf_counter() - wall0
    x, f = [], []
    for group in names:
        cols = []
        for n in group:
            _, step_numbers, values = series.time_series_real_samples(cl, cv[n], from_step=1, sample_count=steps)
            check(list(step_numbers) == list(range(1, steps + 1)), f"reading the samples of {n}")
            cols.append(np.array(values))
        x.append(cols[0])
        f.append(cols[1])
    res = result("libcosimpy", "jacobi", x, f, h, speed, behind, steps, wall)
    res["real_time_factor"] = (steps - 1) * h / wall
    return res


def run_fmpy(path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    if not path.endswith(".ssp"):
        raise SystemExit("error: fmpy's simulate_ssp reads .ssp archives only")
    ssd = read_ssd(path)
    # simulate_ssp applies no SSD parameter bindings itself: pass them, prefixed by the component.
    pset = ParameterSet(name="initialValues", parameters=[])
    for comp in ssd.system.elements:
        for b in comp.parameterBindings:
            for ps in b.parameterValues:
                for p in ps.parameters:
                    pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    cl_name, speed, behind, stop, h = system_facts(path)
    steps = int(round(stop / h))
    wall0 = time.perf_counter()
    try:
        r = simulate_ssp(path, stop_time=steps * h - 0.5 * h, step_size=h, parameter_set=pset)
    except Exception as e:
        raise SystemExit(f"error: fmpy's simulate_ssp cannot run this system: {e}")
    wall = time.perf_counter() - wall0
    x, f = [], []
    for k in range(1, len(behind) + 1):
        pre = f"{cl_name}.pantograph{k}_"
        # simulate_ssp records the connectors (the contact line names its outputs as connectors)
        x.append(np.asarray(r[pre + "position_m"]))
        f.append(np.asarray(r[pre + "contact_force_n"]))
    return result("fmpy-ssp", "jacobi (fmpy.ssp, inputs start at 0)", x, f, h, speed, behind, len(r), wall)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default=os.path.join(TARGET, "fmu", "vehicle.ssp"), help="the system: an .ssp (or, for libcosim, .ssd) file")
    ap.add_argument("--step-s", type=float, default=None, help="libcosim's base step instead of the default experiment's")
    ap.add_argument("--fmpy", action="store_true", help="fmpy's SSP support instead of libcosim")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    res = run_fmpy(a.ssp) if a.fmpy else run_libcosim(a.ssp, a.step_s)
    if a.json:
        print(json.dumps(res))
        return
    for p in res["pantographs"]:
        print(f"pantograph {p['pantograph']} ({p['behind_m']:g} m behind the lead): mean {p['mean_n']:.2f} N, std {p['std_n']:.2f} N, "
              f"max {p['max_n']:.1f} N, min {p['min_n']:.1f} N, loss {p['loss_pct']:.2f} %")
    print(f"{res['master']} on {os.path.basename(a.ssp)} ({res['coupling']}, step {res['dt_s']} s): "
          + "; ".join(f"p{p['pantograph']} std {p['std_n']:.2f} N" for p in res["pantographs"])
          + f"; {res['real_time_factor']:.1f}x real time")


if __name__ == "__main__":
    main()
