"""The vehicle system (two car bodies under one ContactLine FMU, which holds the catenary, both
pantographs and their contacts) in three masters and in process.

- scripts/vehicle.py: a plain fmpy master on target/fmu/vehicle.ssp (Gauss-Seidel: the cars, then the
  contact line on the roofs' new motion, the order of `contactline run --train-body`; with
  --jacobi --ns-clock, libcosim's order and clock);
- scripts/vehicle_ssp.py: libcosim (libcosimpy) reading the SSP file itself (fixed-step Jacobi, 1 ms),
  or with --fmpy fmpy's own SSP support (simulate_ssp);
- `contactline run --pantographs 2 --spacing-m 200 --train-body`: the in-process reference.

The stiff contact never crosses a master, only the soft roof coupling does: every master is within
0.5 % of the in-process run for σ, mean and max of every pantograph, and the fmpy master, stepping in
the in-process order, is the in-process run (1e-6 relative; round-off in practice). Needs the FMUs,
the SSP and the release binary (scripts/test-all builds them).
"""
import csv
import functools
import json
import os
import subprocess
import sys
import zipfile


from project import BIN, FMU_DIR, ROOT, script

SSP = os.path.join(FMU_DIR, "vehicle.ssp")
SSD = os.path.join(ROOT, "systems", "vehicle.ssd")
REL = 1e-6
TARGET = 0.005  # the target: every master within 0.5 % of `contactline run --train-body`
KEYS = ("std_n", "mean_n", "max_n")


@functools.lru_cache(maxsize=None)
def result(master, *options):
    if master == "fmpy":
        cmd = [sys.executable, script("vehicle.py"), "--ssp", SSP]
    elif master == "libcosim":
        cmd = [sys.executable, script("vehicle_ssp.py"), "--ssp", SSP]
    elif master == "fmpy-ssp":
        cmd = [sys.executable, script("vehicle_ssp.py"), "--ssp", SSP, "--fmpy"]
    elif master == "run":
        cmd = [BIN, "run", "--pantographs", "2", "--spacing-m", "200", "--train-body"]
    else:
        raise ValueError(master)
    p = subprocess.run(cmd + list(options) + ["--json"], capture_output=True, text=True)
    assert p.returncode == 0, f"{' '.join(cmd)} failed:\n{p.stderr}"
    return json.loads(p.stdout)


def sigmas(r):
    return [p["std_n"] for p in r["pantographs"]]


def differences(a, b):
    """Relative differences {(pantograph, key): d} of a against b."""
    assert len(a["pantographs"]) == len(b["pantographs"]) == 2
    return {(pa["pantograph"], key): abs(pa[key] - pb[key]) / abs(pb[key])
            for pa, pb in zip(a["pantographs"], b["pantographs"]) for key in KEYS}


def assert_close(a, b, rel, what):
    for (k, key), d in differences(a, b).items():
        assert d < rel, f"{what}: pantograph {k} {key} differs by {d:.2e} (limit {rel:g})"


def test_the_ssp_file_is_valid_and_complete():
    from fmpy.ssp.ssd import read_ssd

    with zipfile.ZipFile(SSP) as z:
        names = sorted(z.namelist())
    assert {"SystemStructure.ssd", "resources/TrainBody.fmu", "resources/ContactLine.fmu"} <= set(names)
    assert not any(n.endswith(("Pantograph.fmu", "Catenary.fmu")) for n in names), names
    ssd = read_ssd(SSP, validate=True)  # against the SSP 1.0 schema fmpy ships
    assert sorted(c.name for c in ssd.system.elements) == ["car1", "car2", "contact_line"]
    # per car: roof displacement and velocity to the contact line, the roof force back
    assert len(ssd.system.connections) == 2 * 3
    # the committed systems/vehicle.ssd is the same system with the FMUs in target/fmu
    with zipfile.ZipFile(SSP) as z:
        packed = z.read("SystemStructure.ssd").decode()
    committed = open(SSD).read()
    assert committed.replace('source="../target/fmu/', 'source="resources/') == packed


def test_fmpy_master_is_the_in_process_run():
    fm, run = result("fmpy"), result("run")
    assert fm["coupling"] == "gauss-seidel" and fm["steps"] == round(run["simulated_s"] / run["dt_s"])
    assert [p["window_m"] for p in fm["pantographs"]] == [p["window_m"] for p in run["pantographs"]]
    assert [p["samples"] for p in fm["pantographs"]] == [p["samples"] for p in run["pantographs"]]
    assert_close(fm, run, REL, "fmpy (Gauss-Seidel) vs contactline run --train-body")


def test_libcosim_on_the_ssp_is_the_fmpy_master_in_libcosims_order():
    lc, fm = result("libcosim"), result("fmpy", "--jacobi", "--ns-clock")
    assert lc["coupling"] == fm["coupling"] == "jacobi"
    assert_close(lc, fm, REL, "libcosim vs fmpy --jacobi --ns-clock")


def test_libcosim_at_1_ms_is_within_half_a_percent_of_the_in_process_run():
    lc, run = result("libcosim"), result("run")
    assert lc["dt_s"] == 1e-3 and lc["coupling"] == "jacobi"
    assert [p["window_m"] for p in lc["pantographs"]] == [p["window_m"] for p in run["pantographs"]]
    assert_close(lc, run, TARGET, "libcosim (Jacobi, 1 ms) vs contactline run --train-body")
    # Jacobi lags the roof motion by one step: a difference, but not round-off
    assert max(differences(lc, run).values()) > 1e-7


def test_fmpy_simulate_ssp_is_within_half_a_percent_of_the_in_process_run():
    fs, run = result("fmpy-ssp"), result("run")
    assert fs["steps"] == round(run["simulated_s"] / run["dt_s"])
    assert_close(fs, run, TARGET, "fmpy simulate_ssp vs contactline run --train-body")


def test_the_trailing_pantograph_runs_worse():
    for r in (result("fmpy"), result("libcosim"), result("run")):
        lead, trail = sigmas(r)
        assert trail > 1.1 * lead, (lead, trail)


def test_vehicle_py_prints_a_summary_and_writes_csv_and_plot(tmp_path):
    out = tmp_path / "out"
    p = subprocess.run([sys.executable, script("vehicle.py"), "--ssp", SSP, "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert lines[-1].startswith("vehicle co-simulation (gauss-seidel, fmpy)") and "p1 std" in lines[-1] and "p2 std" in lines[-1], lines[-1]
    fm = result("fmpy")
    assert f"p1 std {fm['pantographs'][0]['std_n']:.2f} N" in lines[-1]
    rows = list(csv.reader(open(out / "vehicle.csv")))
    assert rows[0][:3] == ["time_s", "pantograph1_position_m", "pantograph1_total_force_raw_n"]
    assert "pantograph2_total_force_filtered_n" in rows[0] and len(rows) == 1 + fm["steps"]
    png = (out / "vehicle.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000, len(png)
    assert not (out / "vehicle.svg").exists()
    assert f"wrote {out / 'vehicle.csv'} and {out / 'vehicle.png'}" in p.stdout


def test_vehicle_py_writes_nothing_into_the_repository_by_default():
    p = subprocess.run([sys.executable, script("vehicle.py"), "--ssp", SSP], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    wrote = next(line for line in p.stdout.splitlines() if line.startswith("wrote "))
    out = os.path.dirname(wrote[len("wrote "):].split(" and ")[0])
    try:
        assert not os.path.realpath(out).startswith(os.path.realpath(ROOT) + os.sep), out
        assert os.path.isfile(os.path.join(out, "vehicle.csv"))
    finally:
        import shutil
        shutil.rmtree(out, ignore_errors=True)


def test_libcosim_loads_the_committed_ssd():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(SSD)
    assert sorted(s.name.decode() for s in ex.slave_infos()) == ["car1", "car2", "contact_line"]


def test_simulate_fmu_runs_the_contact_line_fmu_with_its_defaults():
    """fmpy's one-call simulation of ContactLine.fmu alone (a rigid roof): its default experiment
    covers the default line at the default speed, and it is `contactline run`'s contact force."""
    import numpy as np
    from fmpy import simulate_fmu

    r = simulate_fmu(os.path.join(FMU_DIR, "ContactLine.fmu"), output=["pantograph1_contact_force_n", "pantograph1_position_m"])
    assert abs(r["time"][-1] - 6.0) < 1e-9
    x, f = r["pantograph1_position_m"], r["pantograph1_contact_force_n"]
    assert 500.0 < x[-1] < 548.0
    run = subprocess.run([BIN, "run", "--json"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    mean = json.loads(run.stdout)["mean_n"]
    win = (x >= 165.0) & (x < 385.0)  # spans 4-7, the default statistics window
    assert abs(np.mean(f[win]) - mean) < 0.01 * mean


def test_a_speed_ramp_through_the_fmus_is_the_in_process_ramp(tmp_path):
    """250 km/h until 1.5 s, then linear to 300 km/h at 3.5 s: the master sets every speed input at
    each step's start; the contact line and the TrainBody FMUs integrate it, the uplift follows it."""
    scenario = tmp_path / "ramp.json"
    scenario.write_text(json.dumps({"pantographs": 2, "spacing_m": 200.0, "train_body": {},
                                    "stats_spans": [4, 9], "speed_profile": [[1.5, 250.0], [3.5, 300.0]]}))
    p = subprocess.run([BIN, "run", "--scenario", str(scenario), "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    run = json.loads(p.stdout)
    fm = result("fmpy", "--speed-profile", "1.5:250,3.5:300")
    assert run["speed_kmh"] == fm["speed_kmh"] == 250.0
    assert_close(fm, run, REL, "fmpy vs contactline run, speed ramp")
    # and it is not the constant-speed run (the trailing pantograph's window lies in the ramp)
    const = result("fmpy")
    diff = max(abs(p[k] - q[k]) for p, q in zip(fm["pantographs"], const["pantographs"]) for k in ("std_n", "mean_n"))
    assert diff > 1.0, diff
