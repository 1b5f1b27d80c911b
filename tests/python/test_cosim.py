"""The fmpy co-simulation of both FMUs against the in-process `contactline run`."""
import json
import subprocess
import sys

from project import BIN, script


def test_fmpy_cosimulation_agrees_with_the_in_process_run():
    cosim = json.loads(subprocess.run([sys.executable, script("cosim.py"), "--json"],
                                      check=True, capture_output=True, text=True).stdout)
    run = json.loads(subprocess.run([BIN, "run", "--start", "at-rest", "--json"], check=True, capture_output=True, text=True).stdout)
    # Same coupling order and step: the raw forces are the same; only the filter's
    # implementation differs (Python vs Rust), so σ agrees to round-off.
    assert abs(cosim["std_n"] - run["std_n"]) / run["std_n"] < 1e-9
    assert abs(cosim["mean_n"] - run["mean_n"]) / run["mean_n"] < 1e-9
    # The same samples in contact loss; the percentages differ only in the last bit (100·k/n vs
    # the mean of a boolean array).
    assert abs(cosim["loss_pct"] - run["loss_pct"]) < 1e-12
