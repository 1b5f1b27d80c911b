"""What the split FMUs refuse, and every line file of data/ in Catenary.fmu.

No silent blow-up: a communication step beyond the contact's stable limit, a force beyond a
physical bound, a parameter that disagrees between the two FMUs: each is fmi2Error with a logged
message naming the variable and the value, never fmi2OK with a runaway state."""
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from project import BIN, ROOT, script

DATA = sorted(p.name for p in (pathlib.Path(ROOT) / "data").glob("*.json"))


def started(fmu, name, strings=None, reals=None):
    s = fmu.slave(name)
    s.setupExperiment(startTime=0.0)
    for k, v in (strings or {}).items():
        s.setString([fmu.vr[k]], [v])
    for k, v in (reals or {}).items():
        s.setReal([fmu.vr[k]], [v])
    s.enterInitializationMode()
    return s


def exit_refused(s, *needles):
    """exitInitializationMode fails with a last message naming every one of `needles`; frees `s`."""
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    msg = s.messages[-1][2]
    assert all(n in msg for n in needles), msg
    s.freeInstance()


def pair(fmus, tag, p_strings=None, c_strings=None, p_reals=None, c_reals=None, passes=3, unwired=()):
    """Pantograph and Catenary wired by name (but the names in `unwired`) and initialized by
    `passes` exchanges."""
    P, C = fmus["Pantograph"], fmus["Catenary"]
    p = started(P, f"p-{tag}", p_strings, p_reals)
    c = started(C, f"c-{tag}", c_strings, c_reals)
    links = lambda a, b: [(a.vr[n], b.vr[n]) for n, v in a.var.items()
                          if v.causality == "output" and v.type == "Real" and n in b.var and b.var[n].causality == "input"
                          and n not in unwired]
    p2c, c2p = links(P, C), links(C, P)

    def exchange(src, dst, ls):
        dst.setReal([d for _, d in ls], src.getReal([s for s, _ in ls]))
    for _ in range(passes):
        exchange(p, c, p2c)
        exchange(c, p, c2p)
    return p, c, lambda: exchange(p, c, p2c), lambda: exchange(c, p, c2p)


def gauss_seidel(fmus, wired, steps, h=1e-3):
    """The pair from `pair` out of initialization, `steps` of a plain Gauss-Seidel
    co-simulation (the Pantograph's step, then the Catenary's, communication step h), then
    terminated and freed: the Catenary's total contact force after each step."""
    p, c, to_c, to_p = wired
    for s in (p, c):
        s.exitInitializationMode()
    C = fmus["Catenary"]
    strips = [C.vr["strip1_contact_force_n"], C.vr["strip2_contact_force_n"]]
    forces = []
    for i in range(steps):
        to_p()
        p.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        to_c()
        c.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        forces.append(sum(c.getReal(strips)))
    for s in (p, c):
        s.terminate()
        s.freeInstance()
    return np.array(forces)


def test_a_step_beyond_5_ms_is_refused(fmus):
    for name in ("Pantograph", "Catenary"):
        s = started(fmus[name], f"big-step-{name}")
        s.exitInitializationMode()
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.006)
        msg = s.messages[-1][2]
        assert "communicationStepSize 0.006" in msg and "0.005" in msg, msg
        s.freeInstance()


def test_a_force_beyond_the_physical_bound_is_refused(fmus):
    P = fmus["Pantograph"]
    s = started(P, "huge-force")
    s.exitInitializationMode()
    s.setReal([P.vr["strip1_contact_force_n"]], [2.0e4])
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    msg = s.messages[-1][2]
    assert "strip1_contact_force_n = 20000" in msg and "10000" in msg, msg
    s.freeInstance()


def test_a_strip_pushed_into_the_wire_is_refused_not_answered(fmus):
    C = fmus["Catenary"]
    s = started(C, "deep-strip", strings={"start": "at-rest"})
    s.exitInitializationMode()
    s.setReal([C.vr["strip1_height_m"]], [6.3])  # a metre into the wire: 50 kN
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    msg = s.messages[-1][2]
    assert "contact force" in msg and "10000" in msg and "6.3" in msg, msg
    s.freeInstance()


def test_speeds_that_disagree_fail_the_initialization_naming_both(fmus):
    P = fmus["Pantograph"]
    p = started(P, "speed-p", reals={"speed_kmh": 300.0})
    p.getReal([P.vr["strip1_height_m"]])
    # what the Catenary FMU reports when its speed_kmh is 250 km/h
    p.setReal([P.vr["catenary_speed_kmh"]], [250.0])
    exit_refused(p, "speed_kmh = 300", "catenary_speed_kmh = 250")


def test_working_height_far_from_the_wire_fails_the_start(fmus):
    P = fmus["Pantograph"]
    p = started(P, "height-p", reals={"working_height_m": 5.8})
    # the Catenary FMU's first iteration: the wire at its support level, 5.3 m
    p.setReal([P.vr[n] for n in ("start_iteration", "wire1_height_m", "wire2_height_m", "strip1_contact_stiffness_n_per_m",
                                 "strip2_contact_stiffness_n_per_m")], [1.0, 5.299, 5.299, 5e4, 5e4])
    with pytest.raises(FMICallException):
        p.exitInitializationMode()
    msg = p.messages[-1][2]
    assert "working_height_m = 5.8" in msg and "wire1_height_m = 5.299" in msg, msg
    p.freeInstance()


def test_the_uplift_lives_in_the_pantograph(fmus):
    """The Catenary takes the pantograph's uplift as an input of the same name."""
    P, C = fmus["Pantograph"], fmus["Catenary"]
    assert P.var["pantograph_uplift_n"].causality == "output"
    assert C.var["pantograph_uplift_n"].causality == "input"
    p, c, _, _ = pair(fmus, "uplift", p_reals={"speed_kmh": 250.0}, c_reals={"speed_kmh": 250.0})
    uplift = 70.0 + 0.00097 * 250.0 ** 2
    assert c.getReal([C.vr["pantograph_uplift_n"]])[0] == pytest.approx(uplift, rel=1e-12)
    # the equilibrium start: the strips' forces sum to the uplift, less what the frame's own
    # springs take where the wire holds the strips off their working position (a few mm)
    f = c.getReal([C.vr["strip1_contact_force_n"], C.vr["strip2_contact_force_n"]])
    assert sum(f) == pytest.approx(uplift, rel=1e-2)
    for s in (p, c):
        s.freeInstance()


@pytest.mark.parametrize("line", DATA)
def test_every_line_file_runs_in_the_catenary_fmu(fmus, line):
    """Every line of data/ (bundled in the FMU's resources) under the finite elements, which take
    stitch wires, wire changes and tension sections: 0.2 s of a plain Gauss-Seidel co-simulation
    from the equilibrium start 5 m past the first support, forces near the uplift."""
    extra = json.loads((pathlib.Path(ROOT) / "data" / line).read_text())["extra_length_m"]
    wired = pair(fmus, line, c_strings={"catenary_file": line, "catenary_model": "fe"}, c_reals={"start_position_m": extra + 5.0})
    forces = gauss_seidel(fmus, wired, 200)
    assert np.all(np.isfinite(forces)) and forces.min() > 0.0
    # the start is in equilibrium: no impact in the first steps (an at-rest start sees ~1.8 kN)
    assert forces[:10].max() < 1.1 * 157.3, forces[:10]


def test_the_catenary_fmu_in_component_modes_follows_the_finite_elements(fmus):
    """The split pair on the benchmark with the Catenary in fe-components (the finite elements
    stepped in their component modes, the pantograph's forces given to it) against the same pair
    with the finite elements: 0.3 s of a plain Gauss-Seidel co-simulation from the equilibrium
    start, the contact forces within 2 % (RMS of their dynamic part) of each other."""
    line = "benchmark-catenary.json"
    extra = json.loads((pathlib.Path(ROOT) / "data" / line).read_text())["extra_length_m"]
    runs = {}
    for model in ("fe", "fe-components"):
        wired = pair(fmus, f"{model}-{line}", c_strings={"catenary_file": line, "catenary_model": model}, c_reals={"start_position_m": extra + 60.0})
        runs[model] = gauss_seidel(fmus, wired, 300)
    a, b = runs["fe-components"], runs["fe"]
    assert np.all(np.isfinite(a)) and a.min() > 0.0
    dynamic = b - b.mean()
    assert np.sqrt(np.mean((a - b) ** 2)) < 0.02 * np.sqrt(np.mean(dynamic ** 2)) + 0.5, (a[::30], b[::30])


def test_a_line_the_modal_formulation_refuses_names_the_way_out(fmus):
    stitched = [l for l in DATA if "stitched" in l]
    assert stitched, DATA
    C = fmus["Catenary"]
    s = started(C, "modal-stitched", strings={"catenary_file": stitched[0], "catenary_model": "modal"})
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    msg = s.messages[-1][2]
    assert "catenary_model = modal" in msg, msg
    s.freeInstance()


@pytest.mark.parametrize("line", DATA)
def test_every_line_file_runs_in_the_contact_line_fmu(fmus, line):
    """The coupled FMU on every line of data/ (finite elements), on a rigid roof: 0.2 s from
    the equilibrium start, forces positive and without a start impact."""
    F = fmus["ContactLine"]
    s = started(F, f"cl-{line}", strings={"catenary_file": line, "catenary_model": "fe"})
    s.exitInitializationMode()
    vr = F.vr["pantograph1_contact_force_n"]
    forces = []
    for i in range(200):
        s.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
        forces.append(s.getReal([vr])[0])
    forces = np.array(forces)
    assert np.all(np.isfinite(forces)) and forces.min() > 0.0
    assert forces[:10].max() < 1.1 * 157.3, forces[:10]
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("preset", ["benchmark-3mass", "en50318-2002"])
def test_a_single_strip_preset_in_the_split_fmus_is_the_run(preset):
    """A single-strip head (a lumped preset) in Pantograph.fmu + Catenary.fmu: the Catenary made
    two contacts while the Pantograph read strip 1's force alone, about twice the run's mean
    force (281 N against 157 N). Told pantograph_strip_count = 1 by the Pantograph's output of
    the same name, it makes the run's one contact: the plain Gauss-Seidel master gives the run."""
    p = subprocess.run([sys.executable, script("cosim.py"), "--json", "--pantograph", preset], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    c = json.loads(p.stdout)
    r = subprocess.run([BIN, "run", "--json", "--pantograph", preset], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = json.loads(r.stdout)
    for key in ("mean_n", "std_n"):
        assert abs(c[key] - r[key]) <= 1e-9 * abs(r[key]), (preset, key, c[key], r[key])


def test_a_single_strip_head_carries_both_contacts_of_a_catenary_left_at_two(fmus):
    """Without pantograph_strip_count wired the Catenary makes two contacts on the one head; the
    Pantograph carries their sum, so the total force stays near the uplift (not twice it)."""
    P, C = fmus["Pantograph"], fmus["Catenary"]
    assert P.var["pantograph_strip_count"].causality == "output"
    assert C.var["pantograph_strip_count"].causality == "input"
    wired = pair(fmus, "two-on-one", p_strings={"preset": "benchmark-3mass"}, unwired=("pantograph_strip_count",))
    assert wired[0].getReal([P.vr["pantograph_strip_count"]])[0] == 1.0
    mean = np.mean(gauss_seidel(fmus, wired, 1500)[500:])
    assert 0.8 * 157.3 < mean < 1.2 * 157.3, mean


def test_the_strip_count_is_one_or_two(fmus):
    C = fmus["Catenary"]
    s = fmus["Catenary"].slave("strip-count")
    for bad in (1.5, 3.0, 0.0):
        with pytest.raises(FMICallException):
            s.setReal([C.vr["pantograph_strip_count"]], [bad])
        assert "pantograph_strip_count" in s.messages[-1][2], s.messages[-1]
    s.setReal([C.vr["pantograph_strip_count"]], [1.0])
    s.freeInstance()


def test_a_corrupt_model_cache_is_rebuilt_and_said_so(tmp_path):
    """Catenary.fmu rebuilt a corrupt model-cache file without a word (the CLI prints a note):
    the note now reaches the master's logger (fmi2Warning, logStatusWarning, even with logging
    off). Each half runs in its own process: an FMU keeps the models it built in memory."""
    import os
    cache = tmp_path / "cache"
    child = f"""
import json, pathlib, sys
sys.path.insert(0, {str(pathlib.Path(__file__).parent)!r})
from conftest import Fmu
C = Fmu("Catenary", pathlib.Path(sys.argv[1]))
s = C.slave("cache")
s.setupExperiment(startTime=0.0)
s.setString([C.vr["catenary_file"]], [{str(pathlib.Path(ROOT) / "tests/data/small-catenary.json")!r}])
s.enterInitializationMode()
s.exitInitializationMode()
print(json.dumps(s.messages))
s.freeInstance()
"""
    env = dict(os.environ, XDG_CACHE_HOME=str(cache))

    def init(tag):
        p = subprocess.run([sys.executable, "-c", child, str(tmp_path / tag)], capture_output=True, text=True, env=env)
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout.strip().splitlines()[-1])
    first = init("a")
    files = list((cache / "contactline").glob("fe-modal-*.bin"))
    assert len(files) == 1, (files, first)
    assert not any("model cache" in m for _, _, m in first), first
    data = bytearray(files[0].read_bytes())
    data[len(data) // 2] ^= 0xFF
    files[0].write_bytes(bytes(data))
    second = init("b")
    notes = [(st, cat, m) for st, cat, m in second if "model cache" in m]
    assert notes and "rebuilt" in notes[0][2] and notes[0][1] == "logStatusWarning" and notes[0][0] == 1, second
