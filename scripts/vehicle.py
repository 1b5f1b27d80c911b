#!/usr/bin/env python3
"""The vehicle system (car bodies and one ContactLine FMU with the catenary, the pantographs and
their contacts) run by a plain fmpy master.

The system comes from an SSP file: target/fmu/vehicle.ssp by default (built by
`cargo run --release -p fmu-build`), or systems/vehicle.ssd (the same system with the FMUs in
target/fmu). Its components, parameter bindings, connections and default experiment are read
from the SystemStructure.ssd; each component's role follows from its FMU (TrainBody,
ContactLine).

The stiff pantograph-catenary contact is solved inside ContactLine.fmu (the in-process run's
predictor-corrector); the master couples only the roofs. Gauss-Seidel (default, the order of
`contactline run --train-body`): each communication step the car bodies advance under the
pantographs' last roof forces, then the contact line advances on the roofs' new motion and gives
the new roof forces. Everything starts as `contactline run` does: the contact line in the joint
static equilibrium of pantographs and catenary, each car at rest under its pantograph's static
roof force (passed at initialization, as libcosim does).

With --jacobi --ns-clock: libcosim's order and clock instead (every FMU advances from the same
communication point with the others' outputs of the last step; whole-nanosecond time points),
which reproduces libcosim running the same SSP file (scripts/vehicle_ssp.py).

Statistics (EN 50317, 20 Hz low-pass as `contactline run`) are taken for every pantograph over
the same time: the last pantograph over spans 4-9 of the line, each other one over as many
metres shifted by its distance ahead of the last, so that all run on fully developed line.

    python scripts/vehicle.py [--ssp FILE] [--jacobi] [--ns-clock] [--speed-profile T:V,T:V...]
                              [--set COMPONENT.VARIABLE=VALUE ...] [--out DIR] [--json]

Prints each pantograph's statistics, the last line a one-line summary of all; writes
DIR/vehicle.csv and DIR/vehicle.png (matplotlib: each pantograph's raw and filtered contact force
against its position, its statistics window, mean, mean ± 3σ and the statistics; the y range from
the data after the first 0.5 s, so the start spike does not flatten the plot); without --out, DIR
is a new temporary directory (never inside the repository). Prints where it wrote.
"""
import argparse
import json
import os
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cosim import lowpass_20hz  # noqa: E402  (the filter of `contactline run`)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
SPAN_M = 55.0  # span length of the benchmark line
STATS_SPANS = (4, 9)  # the last pantograph's statistics spans (as `contactline run --pantographs 2`)


class Component:
    """One SSD component: its FMU instance, value references by name and parameter bindings."""

    def __init__(self, name, fmu_path, params):
        self.name = name
        self.path = fmu_path
        self.md = read_model_description(fmu_path)
        self.model = self.md.modelName
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.params = params
        self.inputs = {}  # input name -> (source component, source output)
        self.fmu = None

    def load(self):
        """Extract the FMU and load its library."""
        self.dir = extract(self.path)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)

    def apply_params(self):
        for name, (ty, value) in self.params.items():
            vr = [self.vr[name]]
            if ty == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif ty == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            elif ty == "Boolean":
                self.fmu.setBoolean(vr, [value in ("true", "1")])
            else:
                self.fmu.setString(vr, [value])

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])


def read_system(path):
    """Components, connections and the default experiment of an .ssp (zip) or .ssd file."""
    tmp = None
    if path.endswith(".ssp"):
        tmp = tempfile.mkdtemp(prefix="vehicle-ssp-")
        with zipfile.ZipFile(path) as z:
            z.extractall(tmp)
        ssd_path = os.path.join(tmp, "SystemStructure.ssd")
    else:
        ssd_path = path
    base = os.path.dirname(os.path.abspath(ssd_path))
    root = ET.parse(ssd_path).getroot()
    comps = {}
    for c in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        params = {}
        for p in c.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            (v,) = list(p)
            params[p.get("name")] = (v.tag.split("}")[1], v.get("value"))
        comps[c.get("name")] = Component(c.get("name"), os.path.join(base, c.get("source")), params)
    for k in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS):
        comps[k.get("endElement")].inputs[k.get("endConnector")] = (k.get("startElement"), k.get("startConnector"))
    de = root.find("ssd:DefaultExperiment", NS)
    stop = float(de.get("stopTime"))
    algo = de.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    step = float(algo.get("baseStepSize"))
    return comps, stop, step, tmp


def speed_at(profile, t, default):
    """Speed (km/h) of a piecewise-linear profile [(t, v), ...] at t, constant beyond its ends."""
    if not profile:
        return default
    if t <= profile[0][0]:
        return profile[0][1]
    if t >= profile[-1][0]:
        return profile[-1][1]
    for (t0, v0), (t1, v1) in zip(profile, profile[1:]):
        if t < t1:
            return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    return profile[-1][1]


def stats(raw, filtered, x, x0, x1):
    """EN 50317 statistics of the filtered total force over positions [x0, x1)."""
    win = (x >= x0) & (x < x1)
    fw = filtered[win]
    mean, std = fw.mean(), fw.std()
    return dict(mean_n=mean, std_n=std, stat_max_n=mean + 3 * std, stat_min_n=mean - 3 * std, max_n=fw.max(),
                min_n=fw.min(), loss_pct=100.0 * np.mean(raw[win] <= 0.0), samples=int(win.sum()), window_m=[x0, x1])


def plot_range(values, t, skip_s=0.5, pad=0.08):
    """y range of `values` after the start transient (the first `skip_s` seconds: the filter's
    and the contact's settling, a spike of several kN that would flatten the rest), padded."""
    keep = t >= min(skip_s, 0.5 * t[-1])
    lo, hi = float(np.min(values[keep])), float(np.max(values[keep]))
    w = max(hi - lo, 1.0)
    return lo - pad * w, hi + pad * w


def write_png(path, data, filtered, per, title):
    """One panel per pantograph: its raw and 20 Hz low-pass contact force against its position,
    the supports (every SPAN_M metres), its statistics window shaded, mean and mean ± 3σ as lines and the statistics in a box right of
    the plot; y range from the data after the first 0.5 s (the start spike excluded)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(per)
    t = data[:, 0]
    fig, axes = plt.subplots(n, 1, figsize=(13, 1.2 + 2.9 * n), sharex=True, squeeze=False)
    # one y range for all panels: every force after the start, and every mean ± 3σ
    lo = min(min(plot_range(data[:, 2 + 4 * k], t)[0], plot_range(filtered[k], t)[0], per[k]["stat_min_n"]) for k in range(n))
    hi = max(max(plot_range(data[:, 2 + 4 * k], t)[1], plot_range(filtered[k], t)[1], per[k]["stat_max_n"]) for k in range(n))
    lo, hi = lo - 0.03 * (hi - lo), hi + 0.03 * (hi - lo)
    x_lo, x_hi = float(np.min(data[:, 1::4])), float(np.max(data[:, 1::4]))
    for k, (ax, p) in enumerate(zip(axes[:, 0], per)):
        x, raw = data[:, 1 + 4 * k], data[:, 2 + 4 * k]
        every = max(1, len(x) // 4000)
        w0, w1 = p["window_m"]
        ax.axvspan(w0, w1, color="#f2e6c9", zorder=0, label="statistics window")
        for k_s, xs in enumerate(np.arange(SPAN_M, x_hi, SPAN_M)):
            ax.axvline(xs, color="#777777", lw=0.6, zorder=1, label="supports" if k_s == 0 else None)
        ax.plot(x[::every], raw[::every], lw=0.6, color="#9ecae1", label="raw", zorder=2)
        ax.plot(x[::every], filtered[k][::every], lw=1.3, color="#1f4e9c", label="20 Hz low-pass", zorder=3)
        m, sd = p["mean_n"], p["std_n"]
        ax.axhline(m, color="black", lw=1.0, zorder=4, label="mean")
        for y in (m - 3 * sd, m + 3 * sd):
            ax.axhline(y, color="#c0392b", lw=1.0, ls="--", zorder=4)
        ax.plot([], [], color="#c0392b", lw=1.0, ls="--", label="mean ± 3σ")
        ax.set_ylim(lo, hi)
        ax.set_ylabel("contact force (N)")
        where = f"{p['behind_m']:g} m behind the lead" if p["behind_m"] > 0 else "the lead"
        ax.set_title(f"pantograph {p['pantograph']} ({where})", fontsize=10, loc="left")
        ax.grid(True, color="#e6e6e6", lw=0.6)
        box = (f"window {w0:.0f}–{w1:.0f} m\n"
               f"mean   {m:7.1f} N\nσ      {sd:7.1f} N\n"
               f"m + 3σ {p['stat_max_n']:7.1f} N\nm − 3σ {p['stat_min_n']:7.1f} N\n"
               f"max    {p['max_n']:7.1f} N\nmin    {p['min_n']:7.1f} N\n"
               f"loss   {p['loss_pct']:7.2f} %")
        ax.text(1.01, 1.0, box, transform=ax.transAxes, va="top", ha="left", family="monospace", fontsize=9,
                bbox=dict(boxstyle="round", facecolor="white", edgecolor="#999999"))
    axes[0, 0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.12), ncol=6, frameon=False, fontsize=9)
    axes[-1, 0].set_xlabel("position of the pantograph x (m)")
    axes[0, 0].set_xlim(x_lo, x_hi)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout(rect=(0, 0, 0.87, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def summary_line(res):
    parts = [f"p{p['pantograph']} std {p['std_n']:.2f} N mean {p['mean_n']:.2f} N loss {p['loss_pct']:.2f} %" for p in res["pantographs"]]
    return (f"vehicle co-simulation ({res['coupling']}, fmpy) at {res['speed_kmh']} km/h, {res['spacing_m']:g} m apart: "
            + "; ".join(parts) + f"; {res['real_time_factor']:.1f}x real time")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default=os.path.join(TARGET, "fmu", "vehicle.ssp"), help="the system: an .ssp or .ssd file")
    ap.add_argument("--jacobi", action="store_true", help="libcosim's Jacobi coupling order instead of Gauss-Seidel")
    ap.add_argument("--ns-clock", action="store_true", help="libcosim's clock: communication points in whole ns")
    ap.add_argument("--speed-profile", default=None,
                    help="speeds T:V,T:V... (s:km/h), linear between, set on every speed input at each step's start; "
                         "the run goes on until the lead reaches where the default experiment's run ends")
    ap.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                    help="override a parameter binding or start value (repeatable), e.g. car1.irregularity_std_m=0")
    ap.add_argument("--out", default=None, help="directory for vehicle.csv and the plot (default: a new temporary directory)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(a.ssp):
        sys.exit(f"error: {a.ssp} not found (build it with `cargo run --release -p fmu-build`)")
    profile = [tuple(float(v) for v in p.split(":")) for p in a.speed_profile.split(",")] if a.speed_profile else None

    comps, stop, h, tmp = read_system(a.ssp)
    for item in a.set:
        target, _, value = item.partition("=")
        cname, _, var = target.partition(".")
        if cname not in comps or var not in comps[cname].vr:
            sys.exit(f"error: --set {item}: no variable {var!r} in component {cname!r}")
        comps[cname].params[var] = (comps[cname].type[var], value)
    contact = [c for c in comps.values() if c.model == "ContactLine"]
    if len(contact) != 1:
        sys.exit(f"error: {a.ssp}: the vehicle system needs one ContactLine component, found {len(contact)}")
    (cl,) = contact
    cars = [c for c in comps.values() if c.model == "TrainBody"]
    # the default experiment's speed (where the constant-speed run ends) and its parameter binding
    nominal = float(cl.params.get("speed_kmh", ("Real", "300"))[1])
    if profile:
        # The system starts at the profile's first speed: every speed input (the contact line
        # sets the strips' working position for EN 50367's uplift at it, as `contactline run`).
        v0 = speed_at(profile, 0.0, None)
        for c in comps.values():
            if "speed_kmh" in c.vr:
                c.params["speed_kmh"] = ("Real", repr(v0))
    speed = float(cl.params.get("speed_kmh", ("Real", "300"))[1])
    npan = int(cl.params.get("pantograph_count", ("Integer", "1"))[1])
    spacing = float(cl.params.get("spacing_m", ("Real", "200"))[1])
    behind = [k * spacing for k in range(npan)]
    pos_names = [f"pantograph{k}_position_m" for k in range(1, npan + 1)]
    force_names = [f"pantograph{k}_contact_force_n" for k in range(1, npan + 1)]
    roof_force_names = [f"roof{k}_force_n" for k in range(1, npan + 1)]
    speed_inputs = [c for c in comps.values() if "speed_kmh" in c.vr]
    # Which car carries pantograph k, and through which of its mounts (from the connections).
    mount_of = {}  # k -> (car component, its mount number)
    for k in range(1, npan + 1):
        src = cl.inputs.get(f"roof{k}_displacement_m")
        if src is None:
            continue  # a rigid roof under pantograph k
        car = comps[src[0]]
        m = int(src[1][len("roof"):-len("_displacement_m")])
        mount_of[k] = (car, m)
    motion_in = {k: [f"roof{k}_displacement_m", f"roof{k}_velocity_m_per_s"] for k in mount_of}
    motion_out = {k: [f"roof{m}_displacement_m", f"roof{m}_velocity_m_per_s"] for k, (car, m) in mount_of.items()}
    force_in = {c.name: [n for n in c.inputs if c.inputs[n][0] == cl.name] for c in cars}

    # Initialization, as libcosim's: parameters before initialization mode, then the outputs
    # passed to the connected inputs (so each car starts under its pantograph's static roof force).
    everything = list(comps.values())
    for c in everything:
        c.load()
        c.fmu.instantiate()
        c.fmu.setupExperiment(startTime=0.0)
        c.apply_params()
    for c in everything:
        c.fmu.enterInitializationMode()

    def transfer(c):
        names = list(c.inputs)
        c.set(names, [comps[s].get([o])[0] for s, o in (c.inputs[n] for n in names)])

    for _ in range(2):
        for c in everything:
            if c.inputs:
                transfer(c)
    for c in everything:
        c.fmu.exitInitializationMode()

    # The default experiment's stop time gives the steps; with a speed profile the run goes on
    # until the lead reaches the point where the constant-speed run ends.
    steps = int(round(stop / h))
    step_ns = round(h * 1e9)
    if a.ns_clock and abs(step_ns * 1e-9 - h) > 1e-15 * h:
        sys.exit(f"error: the step {h} s is not a whole number of nanoseconds")
    x_lead0 = cl.get(pos_names[:1])[0]
    x_end = x_lead0 + (nominal / 3.6) * h * steps + 1e-9
    roof_force = cl.get(roof_force_names)
    motion = {k: car.get(motion_out[k]) for k, (car, m) in mount_of.items()}

    def to_cars():
        for c in cars:
            if force_in[c.name]:
                c.set(force_in[c.name], [cl.get([cl_out])[0] for cl_out in (c.inputs[n][1] for n in force_in[c.name])])

    rows = []
    wall0 = time.perf_counter()
    i = 0
    x_now = x_lead0
    while True:
        ti, hi = i * h, h
        if a.ns_clock:
            ti = i * step_ns / 1e9
            hi = (i + 1) * step_ns / 1e9 - ti
        if profile:
            v = speed_at(profile, ti, speed)
            if x_now + v / 3.6 * hi > x_end:
                break
            for c in speed_inputs:
                c.set(["speed_kmh"], [v])
        elif i >= steps:
            break
        # the cars get the roof forces of the last step (both orders)
        to_cars()
        if a.jacobi:
            # the contact line gets the roof motion of the last step; everything steps from ti
            for k in mount_of:
                cl.set(motion_in[k], motion[k])
            for c in everything:
                c.fmu.doStep(currentCommunicationPoint=ti, communicationStepSize=hi)
            for k, (car, m) in mount_of.items():
                motion[k] = car.get(motion_out[k])
        else:
            # the cars first, then the contact line on the roofs' new motion
            for c in cars:
                c.fmu.doStep(currentCommunicationPoint=ti, communicationStepSize=hi)
            for k, (car, m) in mount_of.items():
                motion[k] = car.get(motion_out[k])
                cl.set(motion_in[k], motion[k])
            cl.fmu.doStep(currentCommunicationPoint=ti, communicationStepSize=hi)
        x = cl.get(pos_names)
        f = cl.get(force_names)
        roof_force = cl.get(roof_force_names)
        x_now = x[0]
        row = [ti + hi]
        for k in range(npan):
            row += [x[k], f[k], roof_force[k], motion[k + 1][0] if k + 1 in motion else 0.0]
        rows.append(row)
        i += 1
    wall = time.perf_counter() - wall0
    for c in everything:
        c.fmu.terminate()
        c.fmu.freeInstance()
        shutil.rmtree(c.dir, ignore_errors=True)
    if tmp:
        shutil.rmtree(tmp, ignore_errors=True)
    pans = [dict(name=f"{cl.name}.pantograph{k + 1}") for k in range(npan)]

    data = np.array(rows)
    steps = len(rows)
    a0, a1 = (STATS_SPANS[0] - 1) * SPAN_M, STATS_SPANS[1] * SPAN_M
    tail = behind[-1]
    per, filtered = [], []
    for k, p in enumerate(pans):
        x, raw = data[:, 1 + 4 * k], data[:, 2 + 4 * k]
        f = lowpass_20hz(raw, h)
        filtered.append(f)
        ahead = tail - behind[k]
        per.append(dict(pantograph=k + 1, component=p["name"], behind_m=behind[k], **stats(raw, f, x, a0 + ahead, a1 + ahead),
                        roof_force_mean_n=float(np.mean(data[:, 3 + 4 * k]))))
    res = dict(master="fmpy", coupling="jacobi" if a.jacobi else "gauss-seidel", speed_kmh=speed, spacing_m=spacing,
               pantographs=per, simulated_s=steps * h, wall_s=wall, real_time_factor=steps * h / wall, dt_s=h, steps=steps)

    if a.out is None:
        a.out = tempfile.mkdtemp(prefix="vehicle-")
    os.makedirs(a.out, exist_ok=True)
    header = ["time_s"]
    cols = [data[:, 0]]
    for k in range(len(pans)):
        n = k + 1
        header += [f"pantograph{n}_position_m", f"pantograph{n}_total_force_raw_n", f"pantograph{n}_total_force_filtered_n",
                   f"pantograph{n}_roof_force_n", f"pantograph{n}_roof_displacement_m"]
        cols += [data[:, 1 + 4 * k], data[:, 2 + 4 * k], filtered[k], data[:, 3 + 4 * k], data[:, 4 + 4 * k]]
    np.savetxt(os.path.join(a.out, "vehicle.csv"), np.column_stack(cols), delimiter=",", header=",".join(header), comments="")
    title = f"Contact force of the pantographs at {speed:g} km/h, {spacing:g} m apart (EN 50317 statistics, 20 Hz low-pass)"
    write_png(os.path.join(a.out, "vehicle.png"), data, filtered, per, title)

    if a.json:
        print(json.dumps(res))
        return
    for p in per:
        print(f"pantograph {p['pantograph']} ({p['component']}, {p['behind_m']:g} m behind the lead, window {p['window_m'][0]:g}-{p['window_m'][1]:g} m): "
              f"mean {p['mean_n']:.2f} N, std {p['std_n']:.2f} N, max {p['max_n']:.1f} N, min {p['min_n']:.1f} N, "
              f"loss {p['loss_pct']:.2f} %, mean roof force {p['roof_force_mean_n']:.1f} N")
    print(f"wrote {os.path.join(a.out, 'vehicle.csv')} and {os.path.join(a.out, 'vehicle.png')}")
    print(summary_line(res))


if __name__ == "__main__":
    main()
