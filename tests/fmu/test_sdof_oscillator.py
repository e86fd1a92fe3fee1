"""SdofOscillator.fmu (examples/partners/sdof_oscillator) checked with fmpy (pytest).

The FMU comes from the `osc_fmu` fixture (conftest.py: $SDOF_OSCILLATOR_FMU or a fresh build).
"""

import math
import struct
from pathlib import Path

import pytest
from conftest import unpacked_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
OUTPUTS = ["x", "v", "a", "position", "velocity"]
# The FMU steps the exact solution, so the only error is rounding, growing about linearly
# with the number of steps (about 1e-13 of the amplitude per 1000 steps): 1e-10 is ample.
TOL = 1e-10


@pytest.fixture(scope="session")
def fmu_path(osc_fmu):
    return osc_fmu


@pytest.fixture(scope="session")
def unpacked(fmu_path):
    with unpacked_fmu(fmu_path, "sdof unzip ") as u:
        yield u


def new_slave(unpacked, name="sdof", start_time=0.0, init=True, **params):
    md, d, vrs = unpacked
    s = FMU2Slave(guid=md.guid, unzipDirectory=d,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    if init:
        s.setupExperiment(startTime=start_time)
        s.enterInitializationMode()
        if params:
            s.setReal([vrs[k] for k in params], [float(v) for v in params.values()])
        s.exitInitializationMode()
    return s


def outputs(s, vrs):
    return s.getReal([vrs[n] for n in OUTPUTS])


def free_response(x0, fn, zeta, t):
    """Damped free vibration from x0 at rest (Chopra, Dynamics of Structures, eq. 2.2.4)."""
    w = 2.0 * math.pi * fn
    r = math.sqrt(1.0 - zeta * zeta)
    wd = w * r
    return x0 * math.exp(-zeta * w * t) * (math.cos(wd * t) + zeta / r * math.sin(wd * t))


def test_validate(fmu_path):
    problems = validate_fmu(fmu_path)
    assert problems == [], problems


def test_model_description(unpacked):
    md, _, vrs = unpacked
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "SdofOscillator"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    starts = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert starts == {"modal_mass": "1.0e6", "natural_frequency": "0.33", "damping_ratio": "0.02",
                      "x0": "0.0", "v0": "0.0", "carriage_position": "0.0",
                      "carriage_velocity": "0.0"}
    assert [u.variable.name for u in md.outputs] == OUTPUTS
    assert all(vrs[o] == 8 + i for i, o in enumerate(OUTPUTS))


@pytest.mark.parametrize("h", [0.01, 0.237, 1.5])
def test_free_vibration_matches_closed_form(unpacked, h):
    _, _, vrs = unpacked
    x0, fn, zeta = 0.4, 0.33, 0.02
    s = new_slave(unpacked, x0=x0)
    t = 0.0
    for n in range(1, int(30.0 / h) + 1):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        x = s.getReal([vrs["x"]])[0]
        assert abs(x - free_response(x0, fn, zeta, n * h)) <= TOL * x0, t
    s.terminate()
    s.freeInstance()


def test_carriage_position_and_velocity(unpacked):
    _, _, vrs = unpacked
    cp, cv, t0, h, force = 10.0, -0.25, 1.0, 0.1, 2.0e5
    s = new_slave(unpacked, start_time=t0, carriage_position=cp, carriage_velocity=cv)
    assert outputs(s, vrs) == [0.0, 0.0, 0.0, cp, cv]
    t = t0
    for _ in range(50):
        s.setReal([vrs["force"]], [force])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        x, v, a, pos, vel = outputs(s, vrs)
        assert abs(pos - (cp + cv * (t - t0) + x)) <= 1e-12 * cp
        assert vel == cv + v
    k = 1.0e6 * (2.0 * math.pi * 0.33) ** 2
    assert 0.0 < x < 2.0 * force / k  # pushed along +x, at most the dynamic overshoot
    s.terminate()
    s.freeInstance()


def test_state_get_set_and_serialize_reproduce_bits(unpacked):
    _, _, vrs = unpacked

    def drive(s, t, n):
        rows = []
        for i in range(n):
            s.setReal([vrs["force"]], [1.0e5 * math.sin(0.3 * i)])
            s.doStep(currentCommunicationPoint=t, communicationStepSize=0.05)
            t += 0.05
            rows.append([struct.pack("<d", v) for v in outputs(s, vrs)])
        return t, rows

    a = new_slave(unpacked, "a", x0=0.2, v0=-0.1, carriage_velocity=0.5)
    t, _ = drive(a, 0.0, 10)
    state = a.getFMUstate()
    data = a.serializeFMUstate(state)
    assert bytes(data[:8]) == b"SDOFFMU\0"
    _, first = drive(a, t, 30)
    a.setFMUstate(state)
    _, again = drive(a, t, 30)
    assert first == again
    a.freeFMUstate(state)

    b = new_slave(unpacked, "b", init=False)
    sb = b.deSerializeFMUstate(data)
    b.setFMUstate(sb)
    b.freeFMUstate(sb)
    _, restored = drive(b, t, 30)
    assert first == restored
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_nan_force_is_an_error_and_the_process_continues(unpacked, capsys):
    _, _, vrs = unpacked
    s = new_slave(unpacked, "nan")
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    s.setReal([vrs["force"]], [float("nan")])
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.1)
    assert "not finite" in capsys.readouterr().out  # logged through the fmpy logger
    s.reset()  # usable again
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)
    s.terminate()
    s.freeInstance()


def test_misuse_returns_errors(unpacked):
    md, d, vrs = unpacked
    bad = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                    modelIdentifier="SdofOscillator", instanceName="bad guid")
    with pytest.raises(Exception):
        bad.instantiate()
    s = new_slave(unpacked, "bad params", init=False)
    s.enterInitializationMode()
    s.setReal([vrs["modal_mass"]], [-1.0])
    with pytest.raises(Exception):
        s.exitInitializationMode()
    s.freeInstance()

    s = new_slave(unpacked, "misuse")
    with pytest.raises(Exception):
        s.setReal([vrs["modal_mass"]], [2.0])  # parameter after initialization
    with pytest.raises(Exception):
        s.setReal([vrs["x"]], [1.0])  # output
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=-0.1)
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=3.0, communicationStepSize=0.1)  # wrong time
    with pytest.raises(Exception):
        s.exitInitializationMode()  # wrong state
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)  # still usable
    s.terminate()
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.1)  # after terminate
    s.freeInstance()


def test_simulate_fmu_smoke(fmu_path):
    from fmpy import simulate_fmu
    result = simulate_fmu(fmu_path, stop_time=5.0, output_interval=0.05,
                          start_values={"x0": 0.1}, output=["x", "position"])
    assert len(result) >= 100
    assert result["x"][0] == 0.1
    assert all(abs(x) <= 0.1 for x in result["x"])
