"""The vehicle system (two car bodies, two pantographs, one catenary) in three masters and in process.

- scripts/vehicle.py: a plain fmpy master on target/fmu/vehicle.ssp (Gauss-Seidel with the pantograph
  corrector, the order of `contactline run`; with --jacobi --ns-clock, libcosim's order and clock);
- scripts/vehicle_ssp.py: libcosim (libcosimpy) reading the SSP file itself (Jacobi);
- `contactline run --pantographs 2 --spacing-m 200 --train-body --start at-rest`: the in-process reference
  (the FMU co-simulations start at rest).

σ of each pantograph agrees within 1e-6 relative where the coupling order is the same, else within 2 %
(libcosim's Jacobi lags the coupling by one step: at its 1 ms default it is 4-6 % off, so it runs at
0.2 ms for that comparison). Needs the FMUs, the SSP and the release binary (scripts/test-all builds them).
Each run builds the 20-span catenary's modes (~20 s) in its own process.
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


@functools.lru_cache(maxsize=None)
def result(master, *options):
    if master == "fmpy":
        cmd = [sys.executable, script("vehicle.py"), "--ssp", SSP]
    elif master == "libcosim":
        cmd = [sys.executable, script("vehicle_ssp.py"), "--ssp", SSP]
    elif master == "run":
        cmd = [BIN, "run", "--pantographs", "2", "--spacing-m", "200", "--train-body", "--start", "at-rest"]
    else:
        raise ValueError(master)
    p = subprocess.run(cmd + list(options) + ["--json"], capture_output=True, text=True)
    assert p.returncode == 0, f"{' '.join(cmd)} failed:\n{p.stderr}"
    return json.loads(p.stdout)


def sigmas(r):
    return [p["std_n"] for p in r["pantographs"]]


def assert_close(a, b, rel, what):
    assert len(a["pantographs"]) == len(b["pantographs"]) == 2
    for pa, pb in zip(a["pantographs"], b["pantographs"]):
        for key in ("std_n", "mean_n"):
            d = abs(pa[key] - pb[key]) / abs(pb[key])
            assert d < rel, f"{what}: pantograph {pa['pantograph']} {key} {pa[key]!r} vs {pb[key]!r} ({d:.2e})"


def test_the_ssp_file_is_valid_and_complete():
    from fmpy.ssp.ssd import read_ssd

    with zipfile.ZipFile(SSP) as z:
        names = sorted(z.namelist())
    assert {"SystemStructure.ssd", "resources/TrainBody.fmu", "resources/Pantograph.fmu", "resources/Catenary.fmu"} <= set(names)
    ssd = read_ssd(SSP, validate=True)  # against the SSP 1.0 schema fmpy ships
    assert sorted(c.name for c in ssd.system.elements) == ["car1", "car2", "catenary", "pantograph1", "pantograph2"]
    assert len(ssd.system.connections) == 2 * (3 + 4)
    # the committed systems/vehicle.ssd is the same system with the FMUs in target/fmu
    with zipfile.ZipFile(SSP) as z:
        packed = z.read("SystemStructure.ssd").decode()
    committed = open(SSD).read()
    assert committed.replace('source="../target/fmu/', 'source="resources/') == packed


def test_fmpy_master_agrees_with_the_in_process_run():
    fm, run = result("fmpy"), result("run")
    assert fm["coupling"] == "gauss-seidel" and fm["steps"] == round(run["simulated_s"] / run["dt_s"])
    assert [p["window_m"] for p in fm["pantographs"]] == [p["window_m"] for p in run["pantographs"]]
    assert_close(fm, run, REL, "fmpy (Gauss-Seidel) vs contactline run")


def test_libcosim_on_the_ssp_is_the_fmpy_master_in_libcosims_order():
    lc, fm = result("libcosim"), result("fmpy", "--jacobi", "--ns-clock")
    assert lc["coupling"] == fm["coupling"] == "jacobi"
    assert_close(lc, fm, REL, "libcosim vs fmpy --jacobi --ns-clock")


def test_libcosim_on_the_ssp_agrees_with_the_in_process_run_within_2_percent():
    lc, run = result("libcosim", "--step-s", "0.0002"), result("run")
    assert_close(lc, run, 0.02, "libcosim (Jacobi, 0.2 ms) vs contactline run (Gauss-Seidel, 1 ms)")
    # at 1 ms the one-step lag of Jacobi shows: not round-off
    one = result("libcosim")
    assert max(abs(a - b) / b for a, b in zip(sigmas(one), sigmas(run))) > 0.01


def test_the_trailing_pantograph_runs_worse():
    for r in (result("fmpy"), result("run")):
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
    svg = (out / "vehicle.svg").read_text()
    assert svg.count("<polyline") == 2 and "pantograph 2" in svg


def test_libcosim_loads_the_committed_ssd_and_fmpy_cannot_set_its_strings():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(SSD)
    assert sorted(s.name.decode() for s in ex.slave_infos()) == ["car1", "car2", "catenary", "pantograph1", "pantograph2"]
    # fmpy 0.3.32's simulate_ssp sets no String variables (the pantograph preset, the catenary file)
    p = subprocess.run([sys.executable, script("vehicle_ssp.py"), "--ssp", SSP, "--fmpy"],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "Unsupported type: String" in p.stderr, p.stderr


def test_a_speed_ramp_through_the_fmus_is_the_in_process_ramp(tmp_path):
    """250 km/h until 1.5 s, then linear to 300 km/h at 3.5 s: the master sets every speed input at
    each step's start; the Catenary and TrainBody FMUs integrate it, the Pantograph FMUs' uplift follows it."""
    scenario = tmp_path / "ramp.json"
    scenario.write_text(json.dumps({"pantographs": 2, "spacing_m": 200.0, "train_body": {}, "start_state": "at-rest",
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
