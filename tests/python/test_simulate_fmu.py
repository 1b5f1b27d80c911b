"""Each FMU alone under fmpy.simulate_fmu: with all its defaults (the DefaultExperiment), and with
a scripted input."""
import os
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import NAMES, fmu_path
from project import FMU_DIR as FMU

# Every FMU fmu-build packs; ContactLine only once it is built (the others are built if missing).
ALL = NAMES + [n for n in ["ContactLine"] if n not in NAMES]


def packaged(name):
    if name in NAMES:
        return str(fmu_path(name))
    p = os.path.join(FMU, f"{name}.fmu")
    if not os.path.exists(p):
        pytest.skip(f"{p} not built")
    return p


@pytest.mark.parametrize("name", ALL)
def test_simulate_fmu_with_all_defaults_finishes(name):
    # What a user tries first: no arguments. fmpy steps at the DefaultExperiment's stepSize,
    # doubled while the run has more than 1000 intervals; the contact FMUs refuse steps > 5 ms.
    path = packaged(name)
    de = read_model_description(path).defaultExperiment
    r = simulate_fmu(path)
    assert len(r) > 1
    assert r["time"][-1] == pytest.approx(float(de.stopTime), abs=1e-9)
    for field in r.dtype.names:
        if r.dtype[field].kind == "f":
            assert np.all(np.isfinite(r[field])), field


@pytest.mark.parametrize("name", ALL)
def test_reals_with_a_unit_carry_a_quantity_and_the_page_a_guide(name):
    path = packaged(name)
    md = read_model_description(path)
    reals = [v for v in md.modelVariables if v.type == "Real" and v.unit]
    assert reals and all(v.quantity for v in reals), [v.name for v in reals if not v.quantity]
    with zipfile.ZipFile(path) as z:
        page = z.read("documentation/index.html").decode()
    assert "<h2>Variables</h2>" in page
    if name in ("TrainBody", "Oscillator"):
        assert page.index("FMU2Slave") < page.index("<h2>Variables</h2>"), "the guide stands above the tables"


def test_pantograph_under_its_own_uplift_stays_at_the_working_height():
    uplift = 157.3
    t = np.linspace(0.0, 1.0, 11)
    inputs = np.array([(ti, uplift / 2, uplift / 2) for ti in t],
                      dtype=[("time", np.float64), ("strip1_contact_force_n", np.float64), ("strip2_contact_force_n", np.float64)])
    r = simulate_fmu(os.path.join(FMU, "Pantograph.fmu"), stop_time=1.0, output_interval=1e-3, input=inputs,
                     start_values={"uplift_n": uplift}, output=["strip1_height_m", "strip2_height_m"])
    for name in ("strip1_height_m", "strip2_height_m"):
        assert np.max(np.abs(r[name] - 5.3)) < 1e-6, name


def test_pantograph_pushed_down_moves_down():
    # The two-mass head has one strip: 200 N on it against a 157.3 N uplift.
    t = np.linspace(0.0, 0.5, 6)
    inputs = np.array([(ti, 200.0, 0.0) for ti in t],
                      dtype=[("time", np.float64), ("strip1_contact_force_n", np.float64), ("strip2_contact_force_n", np.float64)])
    r = simulate_fmu(os.path.join(FMU, "Pantograph.fmu"), stop_time=0.5, output_interval=1e-3, input=inputs,
                     start_values={"uplift_n": 157.3, "preset": "en50318-2002"}, output=["strip1_height_m"])
    assert r["strip1_height_m"][-1] < 5.3 - 1e-3


def test_catenary_with_strips_held_at_the_working_height_obeys_the_penalty_law():
    t = np.linspace(0.0, 2.0, 3)
    inputs = np.array([(ti, 5.3, 5.3) for ti in t],
                      dtype=[("time", np.float64), ("strip1_height_m", np.float64), ("strip2_height_m", np.float64)])
    r = simulate_fmu(os.path.join(FMU, "Catenary.fmu"), stop_time=2.0, output_interval=1e-3, input=inputs,
                     start_values={"catenary_file": "benchmark-catenary.json"},
                     output=["strip1_contact_force_n", "strip2_contact_force_n", "wire1_height_m", "wire2_height_m", "position_m"])
    after = r["time"] > 0.0
    for i in (1, 2):
        f, wire = r[f"strip{i}_contact_force_n"][after], r[f"wire{i}_height_m"][after]
        assert np.all(f >= 0.0) and np.all(np.isfinite(f)) and np.mean(f) > 10.0
        # The penalty law, F = k_c max(0, z_strip - z_wire), holds at every output.
        assert np.max(np.abs(f - 50000.0 * np.maximum(0.0, 5.3 - wire))) < 1e-6
    assert abs(r["position_m"][-1] - (5.0 + 300 / 3.6 * 2.0)) < 1e-9
