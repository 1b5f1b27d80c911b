"""The FMUs as a master sees them: fmpy validation, fmpy's low-level FMU2Slave API, libcosimpy.

fmpy raises FMICallException when a call returns fmi2Error; instantiation failure (NULL) raises
a plain Exception("Failed to instantiate model")."""

import subprocess
import sys

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import NAMES, fmu_path

H = 1e-3

# One representative input and parameter per FMU (name, start-ish value).
CASES = {
    "Pantograph": dict(param="uplift_n", input="strip1_contact_force_n", inputs=["strip1_contact_force_n", "strip2_contact_force_n"],
                       outputs=["strip1_height_m", "strip2_height_m", "strip1_velocity_m_per_s", "strip2_velocity_m_per_s"]),
    "Catenary": dict(param="contact_stiffness_n_per_m", input="speed_kmh", inputs=["strip1_height_m", "strip2_height_m"],
                     outputs=["strip1_contact_force_n", "strip2_contact_force_n", "wire1_height_m", "wire2_height_m", "position_m"]),
    "ContactLine": dict(param="spacing_m", input="speed_kmh", inputs=["roof1_displacement_m", "roof1_velocity_m_per_s"],
                        outputs=["pantograph1_strip1_contact_force_n", "pantograph1_strip2_contact_force_n", "roof1_force_n",
                                 "pantograph1_position_m"]),
    "TrainBody": dict(param="mass_kg", input="speed_kmh", inputs=["roof1_force_n"],
                      outputs=["roof1_displacement_m", "roof1_velocity_m_per_s", "bounce_m", "pitch_rad", "position_m"]),
    "Oscillator": dict(param="mass_kg", input="force_n", inputs=["force_n"], outputs=["position_m", "velocity_m_per_s"]),
}


def start(fmu, name, **params):
    s = fmu.slave(name)
    for k, v in params.items():
        s.setReal([fmu.vr[k]], [v])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s


def drive(fmu, s, t0, n):
    """n steps with deterministic input signals; returns the output bits after each step."""
    case = CASES[fmu.name]
    out_vr = [fmu.vr[o] for o in case["outputs"]]
    rows = []
    for i in range(n):
        t = t0 + i * H
        if fmu.name == "Catenary":
            vals = [5.3 + 0.01 * np.sin(7 * t), 5.3 + 0.01 * np.cos(5 * t)]
        elif fmu.name == "ContactLine":
            vals = [0.002 * np.sin(9 * t), 0.018 * np.cos(9 * t)]
        else:
            vals = [50.0 + 20.0 * np.sin(9 * t)] * len(case["inputs"])
        s.setReal([fmu.vr[k] for k in case["inputs"]], [float(v) for v in vals])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        rows.append(s.getReal(out_vr))
    return np.array(rows).view(np.uint64)


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_reports_no_problems(name):
    assert validate_fmu(str(fmu_path(name))) == []
    cli = subprocess.run([sys.executable, "-m", "fmpy.cli", "validate", str(fmu_path(name))],
                         capture_output=True, text=True)
    assert cli.returncode == 0 and "No problems found" in cli.stdout, cli.stdout + cli.stderr


@pytest.mark.parametrize("name", NAMES)
def test_wrong_guid_fails_instantiation_without_crash(fmus, name):
    fmu = fmus[name]
    with pytest.raises(RuntimeError, match="Failed to instantiate.*GUID .* does not match this FMU's GUID"):
        fmu.slave("wrong-guid", guid="{00000000-0000-0000-0000-000000000000}")
    # the process is fine and a correct instance still works
    s = start(fmu, "after-wrong-guid")
    s.doStep(0.0, H)
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_step_before_initialization_is_an_error(fmus, name):
    s = fmus[name].slave("early-step")
    with pytest.raises(FMICallException):
        s.doStep(0.0, H)
    assert any("fmi2DoStep: not allowed in state Instantiated" in m for _, _, m in s.messages), s.messages
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.doStep(0.0, H)
    s.exitInitializationMode()
    s.doStep(0.0, H)
    s.freeInstance()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0])
def test_nan_and_negative_parameters_are_errors(fmus, name, value):
    fmu = fmus[name]
    p = CASES[name]["param"]
    s = fmu.slave("bad-param")
    with pytest.raises(FMICallException):
        s.setReal([fmu.vr[p]], [value])
    msg = s.messages[-1][2]
    assert f"'{p}'" in msg, msg
    assert ("NaN" if value != value else ("inf" if value > 0 else "-1")) in msg, msg
    s.freeInstance()


def test_pantograph_preset_is_checked(fmus):
    fmu = fmus["Pantograph"]
    s = fmu.slave("preset")
    with pytest.raises(FMICallException):
        s.setString([fmu.vr["preset"]], ["magic"])
    assert "unknown preset" in s.messages[-1][2]
    s.setString([fmu.vr["preset"]], ["en50318-2002"])
    s.freeInstance()


def test_catenary_missing_file_fails_initialization(fmus):
    fmu = fmus["Catenary"]
    s = fmu.slave("missing-file")
    s.setString([fmu.vr["catenary_file"]], ["no-such-catenary.json"])
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "no-such-catenary.json" in s.messages[-1][2], s.messages
    s.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_nan_inputs_are_errors(fmus, name):
    fmu = fmus[name]
    s = start(fmu, "nan-input")
    inp = CASES[name]["input"]
    with pytest.raises(FMICallException):
        s.setReal([fmu.vr[inp]], [float("nan")])
    assert f"'{inp}'" in s.messages[-1][2] and "NaN" in s.messages[-1][2]
    s.freeInstance()


def test_outputs_and_fixed_parameters_are_not_settable_while_stepping(fmus):
    fmu = fmus["Catenary"]
    s = start(fmu, "settable")
    with pytest.raises(FMICallException):
        s.setReal([fmu.vr["position_m"]], [1.0])
    s2 = start(fmu, "settable2")
    with pytest.raises(FMICallException):
        s2.setReal([fmu.vr["contact_stiffness_n_per_m"]], [1000.0])
    assert "fixed parameter" in s2.messages[-1][2]
    s.freeInstance()
    s2.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_corrupted_state_blob_is_an_error(fmus, name):
    fmu = fmus[name]
    s = start(fmu, "corrupt")
    drive(fmu, s, 0.0, 5)
    blob = s.serializeFMUstate(s.getFMUstate())
    for i in (0, 9, 14, 25, len(blob) // 2, len(blob) - 1):
        bad = bytearray(blob)
        bad[i] ^= 0xFF
        with pytest.raises(FMICallException):
            s.deSerializeFMUstate(bytes(bad))
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(blob[:-3])
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(b"garbage")
    # a blob of another FMU is refused too (different GUID)
    other = start(fmus["Oscillator" if name != "Oscillator" else "Pantograph"], "other")
    foreign = other.serializeFMUstate(other.getFMUstate())
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(foreign)
    assert any("another GUID" in m or "wrong magic" in m or "variables" in m for _, _, m in s.messages)
    other.freeInstance()
    s.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_rollback_gives_the_same_bits(fmus, name):
    fmu = fmus[name]
    s = start(fmu, "rollback")
    drive(fmu, s, 0.0, 20)
    state = s.getFMUstate()
    a = drive(fmu, s, 20 * H, 50)
    s.setFMUstate(state)
    b = drive(fmu, s, 20 * H, 50)
    assert np.array_equal(a, b)
    s.freeFMUstate(state)
    s.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_serialized_state_in_a_fresh_instance_gives_the_same_bits(fmus, name):
    fmu = fmus[name]
    a = start(fmu, "ser-a")
    drive(fmu, a, 0.0, 30)
    blob = a.serializeFMUstate(a.getFMUstate())
    ra = drive(fmu, a, 30 * H, 40)
    b = fmu.slave("ser-b")
    b.setFMUstate(b.deSerializeFMUstate(blob))
    rb = drive(fmu, b, 30 * H, 40)
    assert np.array_equal(ra, rb)
    a.freeInstance()
    b.freeInstance()


@pytest.mark.parametrize("name", NAMES)
def test_two_instances_in_one_process_are_independent(fmus, name):
    fmu = fmus[name]
    ref = start(fmu, "ref")
    r_ref = drive(fmu, ref, 0.0, 30)
    ref.freeInstance()
    a = start(fmu, "ind-a")
    other_param = {"Pantograph": ("uplift_static_n", 50.0), "Catenary": ("strip_offset_m", 0.4), "ContactLine": ("contact_stiffness_n_per_m", 60000.0),
                   "TrainBody": ("mass_kg", 40000.0), "Oscillator": ("x0_m", 0.3)}[name]
    b = start(fmu, "ind-b", **{other_param[0]: other_param[1]})
    ra, rb = [], []
    for i in range(30):  # interleaved
        ra.append(drive(fmu, a, i * H, 1)[0])
        rb.append(drive(fmu, b, i * H, 1)[0])
    assert np.array_equal(np.array(ra), r_ref)
    assert not np.array_equal(np.array(rb), r_ref)
    a.freeInstance()
    b.freeInstance()


def test_catenary_integrates_speed_to_position(fmus):
    fmu = fmus["Catenary"]
    s = start(fmu, "speed", start_position_m=10.0)
    s.setReal([fmu.vr["speed_kmh"]], [360.0])
    for i in range(100):
        s.doStep(i * H, H)
    assert abs(s.getReal([fmu.vr["position_m"]])[0] - (10.0 + 100.0 * 0.1)) < 1e-9
    s.freeInstance()


def test_libcosimpy_loads_and_steps_both_fmus():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=int(H * 1e9))
    pan = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path("Pantograph")), instance_name="pantograph"))
    cat = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path("Catenary")), instance_name="catenary"))
    assert pan >= 0 and cat >= 0, "libcosim could not load the FMUs"
    vp = {v.name.decode(): v.reference for v in ex.slave_variables(pan)}
    vc = {v.name.decode(): v.reference for v in ex.slave_variables(cat)}
    for i in (1, 2):
        # libcosimc status codes: 0 = success
        assert ex.connect_real_variables(cat, vc[f"strip{i}_contact_force_n"], pan, vp[f"strip{i}_contact_force_n"]) == 0
        assert ex.connect_real_variables(pan, vp[f"strip{i}_height_m"], cat, vc[f"strip{i}_height_m"]) == 0
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.step(200)
    pos, f1 = obs.last_real_values(cat, [vc["position_m"], vc["strip1_contact_force_n"]])
    assert abs(pos - (5.0 + 300 / 3.6 * 0.2)) < 1e-6, pos  # start_position_m defaults to 5 m
    assert np.isfinite(f1) and f1 >= 0.0
    zp = obs.last_real_values(pan, [vp["strip1_height_m"]])[0]
    zc = obs.last_real_values(cat, [vc["wire1_height_m"]])[0]
    assert 5.0 < zp < 5.6 and 5.0 < zc < 5.6, (zp, zc)
