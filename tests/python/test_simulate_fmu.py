"""Each FMU alone under fmpy.simulate_fmu with a scripted input."""
import os

import numpy as np
from fmpy import simulate_fmu

from project import FMU_DIR as FMU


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
