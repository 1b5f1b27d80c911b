"""The three co-simulation masters agree with each other and with the in-process run.

- fmpy: scripts/cosim.py; the Rust master: `contactline cosim`; libcosim: scripts/cosim_libcosim.py.
- libcosim's fixed-step algorithm is Jacobi with a whole-nanosecond clock, and its initialization
  is two Jacobi exchanges of values; fmpy and the Rust master run that same order, clock and
  initialization with `--jacobi --ns-clock --init-order jacobi --init-passes 2`, and their
  default plain Gauss-Seidel order gets the result of `contactline run` (the FMUs apply its
  predictor-corrector and find its start themselves).

Needs the FMUs and the release binary (scripts/test-all builds both first). Each master runs
once per configuration (a few seconds each: most of it is the catenary's modal model).
"""
import functools
import json
import subprocess
import sys

import pytest

from project import BIN, FMU_DIR as FMUS, script
REL = 1e-9


@functools.lru_cache(maxsize=None)
def result(master, *options):
    if master == "fmpy":
        cmd = [sys.executable, script("cosim.py"), "--fmus", FMUS]
    elif master == "rust":
        cmd = [BIN, "cosim", "--fmus", FMUS]
    elif master == "libcosim":
        cmd = [sys.executable, script("cosim_libcosim.py"), "--fmus", FMUS]
    elif master == "run":
        cmd = [BIN, "run"]
    else:
        raise ValueError(master)
    p = subprocess.run(cmd + list(options) + ["--json"], capture_output=True, text=True)
    assert p.returncode == 0, f"{' '.join(cmd)} failed:\n{p.stderr}"
    return json.loads(p.stdout)


def assert_agree(a, b):
    for key in ("mean_n", "std_n"):
        rel = abs(a[key] - b[key]) / abs(b[key])
        assert rel < REL, f"{key}: {a[key]!r} ({a.get('master', 'run')}) vs {b[key]!r} ({b.get('master', 'run')}): {rel:.2e}"
    assert abs(a["loss_pct"] - b["loss_pct"]) < 1e-12  # same samples; last-bit rounding of 100·k/n
    assert a["simulated_s"] == b["simulated_s"] and a["dt_s"] == b["dt_s"]


def test_rust_master_agrees_with_the_in_process_run():
    rust = result("rust")
    assert rust["coupling"] == "gauss-seidel"
    assert_agree(rust, result("run"))


def test_fmpy_and_rust_master_agree_gauss_seidel():
    assert_agree(result("fmpy"), result("rust"))


@pytest.mark.parametrize("master", ["fmpy", "rust"])
def test_libcosim_order_and_clock_reproduced(master):
    lc = result("libcosim")
    assert lc["coupling"] == "jacobi"
    other = result(master, "--jacobi", "--ns-clock", "--init-order", "jacobi", "--init-passes", "2")
    assert other["coupling"] == "jacobi"
    assert_agree(other, lc)


def test_fmpy_and_rust_master_agree_jacobi():
    assert_agree(result("fmpy", "--jacobi"), result("rust", "--jacobi"))


def test_jacobi_is_within_half_a_percent_of_gauss_seidel():
    """Jacobi lags the strips by one step; the Catenary FMU extrapolates them with their
    velocities: a different σ (not round-off), but within 0.5 %, and every master agrees."""
    gs, lc = result("rust"), result("libcosim")
    rel = abs(gs["std_n"] - lc["std_n"]) / gs["std_n"]
    assert 1e-6 < rel < 5e-3, rel


def test_same_json_keys():
    keys = set(result("fmpy"))
    assert set(result("rust")) == keys
    assert set(result("libcosim")) == keys


def test_rust_master_csv(tmp_path):
    out = tmp_path / "out"
    p = subprocess.run([BIN, "cosim", "--fmus", FMUS, "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = (out / "cosim.csv").read_text().splitlines()
    assert lines[0] == "time_s,position_m,strip1_force_raw_n,strip2_force_raw_n,total_force_raw_n,total_force_filtered_n"
    assert len(lines) == 1 + round(result("rust")["simulated_s"] / result("rust")["dt_s"])


def test_rust_master_errors_are_messages_not_crashes(tmp_path):
    p = subprocess.run([BIN, "cosim", "--fmus", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 2 and "Pantograph.fmu" in p.stderr, p.stderr
    (tmp_path / "Pantograph.fmu").write_bytes(b"not a zip")
    p = subprocess.run([BIN, "cosim", "--fmus", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 2 and "unzip" in p.stderr, p.stderr
