"""scripts/study.py (the study on Dask, one `contactline study --serve` process per worker) agrees with `contactline study --json`."""

import json
import subprocess
import sys


from project import BIN, ROOT, script

SCRIPT = script("study.py")

# small: an infeasible case (L1 -15 %), the shared reference, and a varied case of two parameters
SWEEP = ["--parameters", "L1,La", "--ratios=-0.15,0,0.05", "--speeds", "250"]


def cli_rows(binary, args):
    result = subprocess.run([binary, "study", "--json", *args], capture_output=True, text=True, check=True)
    return json.loads(result.stdout)


def dask_rows(args, tmp_path):
    out = tmp_path / "study.json"
    subprocess.run(
        [sys.executable, SCRIPT, "--binary", BIN, "--workers", "2", "--out", str(out), *args],
        check=True,
        cwd=ROOT,
    )
    return json.loads(out.read_text())


def test_dask_sweep_agrees_with_the_cli(binary, tmp_path):
    expected = cli_rows(binary, SWEEP)
    got = dask_rows(SWEEP, tmp_path)
    assert len(got) == len(expected) == 6
    assert [(r["parameter"], r["ratio"]) for r in got] == [(r["parameter"], r["ratio"]) for r in expected]
    for g, e in zip(got, expected):
        assert g == e  # bitwise: the same runs, e computed the same way
    infeasible = [r for r in got if not r["feasible"]]
    assert [(r["parameter"], r["ratio"]) for r in infeasible] == [("L1", -0.15)]
    assert infeasible[0]["reason"] and infeasible[0]["std_n"] is None and infeasible[0]["e"] is None
    for r in got:
        if r["ratio"] == 0:
            assert r["e"] == 0.0


def test_bad_input_is_a_clear_error(binary):
    for args, words in [
        (["--parameters", "L3"], ["L3"]),
        (["--speeds", ""], ["--speeds", "empty"]),
        (["--ratios", "0,0"], ["twice"]),
    ]:
        result = subprocess.run([sys.executable, SCRIPT, "--binary", binary, *args], capture_output=True, text=True)
        assert result.returncode != 0
        assert all(w in result.stderr for w in words), result.stderr
    # errors the CLI finds (a speed above the wave speed) come back from the task
    result = subprocess.run(
        [sys.executable, SCRIPT, "--binary", binary, "--parameters", "L1", "--ratios", "0.05", "--speeds", "900"],
        capture_output=True,
        text=True,
    )
    assert result.returncode != 0 and "wave speed" in result.stderr, result.stderr
