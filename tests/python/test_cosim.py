"""The split FMUs under plain masters (scripts/cosim.py, fmpy) against the in-process `contactline run`.

Every output is wired to the input of the same name; the FMUs find the joint static equilibrium
through the exchange of values in initialization mode and apply the run's predictor-corrector
themselves, so a plain Gauss-Seidel master gets the run's result and a plain Jacobi master one
within a fraction of a percent."""
import functools
import json
import subprocess
import sys

import pytest

from project import BIN, script


@functools.lru_cache(maxsize=None)
def cosim(*options):
    p = subprocess.run([sys.executable, script("cosim.py"), "--json", *options], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


@functools.lru_cache(maxsize=None)
def run(*options):
    p = subprocess.run([BIN, "run", "--json", *options], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def rel(a, b, key):
    return abs(a[key] - b[key]) / abs(b[key])


def test_plain_gauss_seidel_equals_the_in_process_run():
    """Three exchanges in initialization mode reach the run's start; the step is the run's."""
    c, r = cosim(), run()
    assert c["coupling"] == "gauss-seidel" and c["start"] == "equilibrium"
    for key in ("mean_n", "std_n"):
        assert rel(c, r, key) < 1e-9, (key, c[key], r[key])
    assert c["loss_pct"] == r["loss_pct"] == 0.0


def test_at_rest_start_equals_the_run_at_rest():
    c, r = cosim("--start", "at-rest"), run("--start", "at-rest")
    for key in ("mean_n", "std_n"):
        assert rel(c, r, key) < 1e-9, (key, c[key], r[key])


def test_the_masters_rollback_gives_the_same_run():
    c, r = cosim("--coupling", "rollback"), run()
    for key in ("mean_n", "std_n"):
        assert rel(c, r, key) < 1e-9, (key, c[key], r[key])


def test_the_equilibrium_start_converges_with_the_exchanges():
    """One exchange is the at-least-once of a generic master; each more is a Newton step."""
    r = run()
    errors = [rel(cosim("--init-passes", str(n)), r, "std_n") for n in (1, 2, 3)]
    assert errors[0] < 1e-4 and errors[1] < 1e-7 and errors[2] < 1e-10, errors
    # and an at-rest start is visibly different (the start transient): what the start fixes
    assert rel(cosim("--start", "at-rest"), r, "std_n") > 1e-2


@pytest.mark.parametrize("options", [("--coupling", "jacobi"), ("--catenary-first",)])
def test_other_plain_orders_are_within_half_a_percent(options):
    c, r = cosim(*options), run()
    assert rel(c, r, "std_n") < 5e-3, (c["std_n"], r["std_n"])
    assert rel(c, r, "mean_n") < 5e-3
    assert c["loss_pct"] <= r["loss_pct"]
