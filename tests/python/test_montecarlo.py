"""scripts/montecarlo.py (the Monte Carlo on Dask, one CLI process per worker) agrees with
`contactline montecarlo --json`, and the same seed gives the same distribution."""

import json
import subprocess
import sys

import pytest

from project import ROOT, script

SCRIPT = script("montecarlo.py")

# small and quick: a lumped pantograph, statistics over spans 2-3, 5 samples
RUN_FLAGS = ["--pantograph", "benchmark-3mass", "--stats-spans", "2,3"]
SAMPLES, SEED = 5, 11


def cli(binary, *extra, seed=SEED):
    out = subprocess.run([binary, "montecarlo", "--json", "--samples", str(SAMPLES), "--seed", str(seed), *extra, *RUN_FLAGS],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.slow
def test_dask_agrees_with_the_cli(binary, tmp_path):
    expected = cli(binary)
    out = tmp_path / "mc.json"
    subprocess.run([sys.executable, SCRIPT, "--binary", binary, "--workers", "2", "--samples", str(SAMPLES), "--seed", str(SEED),
                    "--out", str(out), "--", *RUN_FLAGS], check=True, cwd=ROOT)
    got = json.loads(out.read_text())
    assert got["workers"] == 2
    assert got["rows"] == expected["rows"]  # bitwise: the same samples, split in two blocks
    for q, d in expected["summary"].items():
        for k, v in d.items():
            assert got["summary"][q][k] == pytest.approx(v, rel=1e-12, abs=1e-12), (q, k)


def test_the_same_seed_gives_the_same_distribution(binary):
    a, b = cli(binary, "--jobs", "1"), cli(binary, "--jobs", "2")
    strip = lambda d: {k: v for k, v in d.items() if "wall" not in k}
    assert strip(a) == strip(b)
    other = cli(binary, seed=SEED + 1)
    assert other["rows"] != a["rows"]
