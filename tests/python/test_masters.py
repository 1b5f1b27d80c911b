"""The three co-simulation masters agree with each other and with the in-process run.

- fmpy: scripts/cosim.py; the Rust master: `contactline cosim`; libcosim: scripts/cosim_libcosim.py.
- libcosim's fixed-step algorithm is Jacobi with a whole-nanosecond clock; fmpy and the Rust
  master run that same order and clock with `--jacobi --ns-clock`, and their default
  Gauss-Seidel order with a constant step is the order of `contactline run`.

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
        # The FMU co-simulations start at rest (the strips meet the undeflected wire).
        cmd = [BIN, "run", "--start", "at-rest"]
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
    other = result(master, "--jacobi", "--ns-clock")
    assert other["coupling"] == "jacobi"
    assert_agree(other, lc)


def test_fmpy_and_rust_master_agree_jacobi():
    assert_agree(result("fmpy", "--jacobi"), result("rust", "--jacobi"))


def test_coupling_order_matters():
    """Jacobi lags the coupling by one step: a visibly different σ (not round-off)."""
    gs, jac = result("rust"), result("rust", "--jacobi")
    assert abs(gs["std_n"] - jac["std_n"]) / gs["std_n"] > 1e-3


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
