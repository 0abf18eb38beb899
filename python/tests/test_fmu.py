"""The FMUs of `vdcgen export fmu`, checked with FMPy (a tool that shares no code with vdcgen):
each passes `fmpy.validate_fmu`; the closed-loop FMU over 5 s at a 1 ms communication step
reproduces `vdcgen simulate --duration 5 -o sim.csv` row by row; the plant FMU and the
controller FMU, connected by a small master loop here, reproduce the same run, and the joint
demo given to the controller, or to the closed loop, as reference inputs reproduces `--motion
joint`; a state saved with fmi2GetFMUstate (or serialized to bytes) and restored runs again
bit for bit; a changed
parameter and a shifted step are caught (the comparison can fail); a step past the model's
domain is `fmi2Error` with the message through the logger. test_fmu_payload.py checks the
payload parameters of a model with runtime parameters.

`.ci/run` exports the three FMUs of model.yaml into VDCGEN_FMU_DIR (closed-loop.fmu, plant.fmu,
controller.fmu) and runs this file with VDCGEN_BIN; without them the tests are skipped."""

import csv
import ctypes
import os
import pathlib
import subprocess

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "model.yaml"
FMU_DIR = os.environ.get("VDCGEN_FMU_DIR")
BIN = os.environ.get("VDCGEN_BIN")
pytestmark = pytest.mark.skipif(
    not (FMU_DIR and BIN), reason="VDCGEN_FMU_DIR and VDCGEN_BIN not set (.ci/run sets them)")

DURATION = 5.0
STEP = 1e-3
TICKS = 5000

# The agreement measured on 2026-12-25 (x86_64 Linux): the FMUs reproduce `vdcgen simulate`
# bit for bit (largest relative difference 0 over every column and row), the same code running
# the same operations in the same order. The tolerance is that: exact equality.
TOLERANCE = 0.0


def fmu(kind):
    return str(pathlib.Path(FMU_DIR) / f"{kind}.fmu")


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """`vdcgen simulate --duration 5 -o sim.csv`: the header and the rows (float() reads Rust's
    shortest round-trip digits back exactly)."""
    out = tmp_path_factory.mktemp("sim") / "sim.csv"
    subprocess.run([BIN, "simulate", "--model", str(MODEL), "--duration", str(DURATION), "-o", str(out)],
                   check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    assert data.shape[0] == TICKS
    return header, data


def largest_relative(a, b):
    """The largest |a − b| / max(|a|, |b|) over all entries (0 where both are 0; NaN = NaN)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    both_nan = np.isnan(a) & np.isnan(b)
    scale = np.maximum(np.abs(a), np.abs(b))
    diff = np.where(both_nan | (a == b), 0.0, np.abs(a - b) / np.where(scale > 0, scale, 1.0))
    diff = np.where(np.isnan(diff), np.inf, diff)
    return float(diff.max())


def output_names(path):
    md = fmpy.read_model_description(path)
    return [v.name for v in md.modelVariables if v.causality == "output"]


@pytest.mark.parametrize("kind", ["closed-loop", "plant", "controller"])
def test_validate(kind):
    assert validate_fmu(fmu(kind)) == []


def closed_loop(start_values=None):
    names = output_names(fmu("closed-loop"))
    result = fmpy.simulate_fmu(fmu("closed-loop"), stop_time=DURATION, step_size=STEP, output_interval=STEP,
                               output=names, start_values=start_values or {})
    return names, result


def is_desired_position(name):
    """The CSV's desired positions, which the closed-loop FMU has as reference inputs."""
    return name.endswith("_desired_rad") or name.endswith("_desired_m") or (
        name.startswith("tcp_desired_") and name.count("_") == 3)


def test_closed_loop_reproduces_simulate(simulated):
    header, data = simulated
    names, result = closed_loop()
    assert names == [h for h in header[1:] if not is_desired_position(h)]
    cols = [header.index(n) for n in names]
    # FMPy records t = 0 and every communication point after it: the CSV's tick k is row k.
    assert np.allclose(result["time"][:TICKS], data[:, 0], rtol=0, atol=1e-12)
    fmu_rows = np.column_stack([result[n][:TICKS] for n in names])
    worst = largest_relative(fmu_rows, data[:, cols])
    print(f"closed-loop FMU against vdcgen simulate: largest relative difference {worst:.3e}")
    assert worst <= TOLERANCE


def test_negative_controls(simulated):
    """A supply pressure 0.1 % lower, and the right run compared one tick late, both fail."""
    header, data = simulated
    names, result = closed_loop({"supply_pressure_Pa": 190e5 * 0.999})
    cols = [header.index(n) for n in names]
    fmu_rows = np.column_stack([result[n][:TICKS] for n in names])
    assert largest_relative(fmu_rows, data[:, cols]) > 1e-6
    names, result = closed_loop()
    shifted = np.column_stack([result[n][1:TICKS + 1] for n in names])
    assert largest_relative(shifted, data[:, cols]) > 1e-6


class Logged:
    """FMI callbacks whose logger keeps every message (through FMPy's proxy, which formats the
    variadic call)."""

    def __init__(self):
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy
        self.messages = []

        def logger(env, name, status, category, message):
            self.messages.append((status, message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self.callbacks))


def slave(kind, tmp_path, logged=None):
    path = fmu(kind)
    md = fmpy.read_model_description(path)
    unzipped = fmpy.extract(path, unzipdir=str(tmp_path / kind))
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=kind)
    s.instantiate(callbacks=logged.callbacks if logged else None)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    return s, refs, md


def master(tmp_path, parameters=None, reference=None):
    """The master of vdcgen simulate's loop: at each tick the plant's state goes to the
    controller (and `reference(t)`'s inputs, when given), its valve commands back to the plant,
    then both step 1 ms. The output names and the rows of plant and controller outputs."""
    plant, pr, pmd = slave("plant", tmp_path)
    ctrl, cr, cmd = slave("controller", tmp_path)
    for s in (plant, ctrl):
        s.setupExperiment(startTime=0.0, stopTime=DURATION)
        s.enterInitializationMode()
    for name, value in (parameters or {}).items():
        ctrl.setBoolean([cr[name]], [value])
    for s in (plant, ctrl):
        s.exitInitializationMode()
    p_out = [v.name for v in pmd.modelVariables if v.causality == "output"]
    c_in = [v.name for v in cmd.modelVariables if v.causality == "input" and v.name in p_out]
    c_out = [v.name for v in cmd.modelVariables if v.causality == "output"]
    p_in = [v.name for v in pmd.modelVariables if v.causality == "input"]
    assert set(p_in) <= set(c_out) and {"theta1_rad", "pressure_a_lift_Pa"} <= set(c_in)
    rows = []
    for k in range(TICKS):
        y = plant.getReal([pr[n] for n in p_out])
        measured = dict(zip(p_out, y))
        ctrl.setReal([cr[n] for n in c_in], [measured[n] for n in c_in])
        if reference:
            desired = reference(k * STEP)
            ctrl.setReal([cr[n] for n in desired], list(desired.values()))
        u = ctrl.getReal([cr[n] for n in c_out])
        command = dict(zip(c_out, u))
        plant.setReal([pr[n] for n in p_in], [command[n] for n in p_in])
        rows.append(y + u)
        plant.doStep(k * STEP, STEP)
        ctrl.doStep(k * STEP, STEP)
    for s in (plant, ctrl):
        s.terminate()
        s.freeInstance()
    return p_out + c_out, np.array(rows)


def test_plant_and_controller_reproduce_simulate(simulated, tmp_path):
    header, data = simulated
    names, rows = master(tmp_path)
    cols = [header.index(n) for n in names]
    worst = largest_relative(rows, data[:, cols])
    print(f"plant + controller FMUs against vdcgen simulate: largest relative difference {worst:.3e} "
          f"over {len(names)} columns")
    assert worst <= TOLERANCE
    # The negative control: the same comparison one tick late fails.
    assert largest_relative(rows[1:], data[:-1, cols]) > 1e-6


# model.yaml's `reference_motion:`, written out here: desired velocities A sin(2πft) from home,
# so θ_d = home + (A/ω)(1 − cos ωt), θ̇_d = A sin ωt, θ̈_d = Aω cos ωt (coordinate, A, f).
JOINT_DEMO = [("theta1", np.radians(10), 0.15, "rad"), ("theta2", np.radians(15), 0.25, "rad"),
              ("x3", 0.1, 0.20, "m")]


@pytest.fixture(scope="module")
def joint_simulated(tmp_path_factory):
    """`vdcgen simulate --motion joint --duration 5 -o joint.csv`: the header and the rows."""
    out = tmp_path_factory.mktemp("joint") / "joint.csv"
    subprocess.run([BIN, "simulate", "--model", str(MODEL), "--motion", "joint", "--duration", str(DURATION),
                    "-o", str(out)], check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def joint_demo(kind):
    """model.yaml's joint demo as the reference inputs of the FMU `kind`: a function of t."""
    md = fmpy.read_model_description(fmu(kind))
    home = {v.name: float(v.start) for v in md.modelVariables if v.name.endswith("_desired_rad")
            or v.name.endswith("_desired_m")}

    def reference(t):
        r = {}
        for c, a, f, u in JOINT_DEMO:
            w = 2 * np.pi * f
            r[f"{c}_desired_{u}"] = home[f"{c}_desired_{u}"] + a / w * (1 - np.cos(w * t))
            r[f"{c}_desired_dot_{u}_per_s"] = a * np.sin(w * t)
            r[f"{c}_desired_ddot_{u}_per_s2"] = a * w * np.cos(w * t)
        return r
    return reference


def test_controller_follows_a_reference_given_as_inputs(tmp_path, joint_simulated):
    """The controller in joint mode fed the joint demo through its reference inputs
    (`demo_reference` off), computed here from the model file's sines, runs as `vdcgen simulate
    --motion joint`; the demo built in (`demo_reference` on) agrees bit for bit."""
    header, data = joint_simulated
    reference = joint_demo("controller")

    names, given = master(tmp_path / "given", {"cartesian": False, "demo_reference": False}, reference)
    cols = [header.index(n) for n in names]
    worst = largest_relative(given, data[:, cols])
    # Measured 2026-12-25: 2.8e-9 relative at most (numpy's cos and sin against libm's differ
    # by an ulp here and there, and 5000 ticks of closed loop carry it on); the tolerance is
    # that with a margin of 3.6.
    print(f"reference as inputs against vdcgen simulate --motion joint: largest relative difference {worst:.3e}")
    assert worst <= 1e-8
    names, built_in = master(tmp_path / "demo", {"cartesian": False})
    assert largest_relative(built_in, data[:, cols]) <= TOLERANCE
    # The negative control: the reference 1 ms late is caught.
    names, late = master(tmp_path / "late", {"cartesian": False, "demo_reference": False},
                         lambda t: reference(t - STEP))
    assert largest_relative(late, data[:, cols]) > 1e-6


def test_step_past_the_domain(tmp_path):
    """A measured θ2 far outside the crane's range: the controller's step is fmi2Error and the
    logger got the engine's message."""
    logged = Logged()
    ctrl, cr, _ = slave("controller", tmp_path, logged)
    ctrl.setupExperiment(startTime=0.0)
    ctrl.enterInitializationMode()
    ctrl.exitInitializationMode()
    ctrl.doStep(0.0, STEP)
    ctrl.setReal([cr["theta2_rad"]], [3.0])
    with pytest.raises(FMICallException) as e:
        ctrl.doStep(STEP, STEP)
    assert e.value.status == 3  # fmi2Error
    errors = [m for status, m in logged.messages if status == 3]
    print("logged:", errors)
    assert errors and "theta[1] = 3 is outside" in errors[-1]
    ctrl.freeInstance()
    # The control: the same steps with θ2 in range succeed.
    ok = Logged()
    ctrl, cr, _ = slave("controller", tmp_path / "ok", ok)
    ctrl.setupExperiment(startTime=0.0)
    ctrl.enterInitializationMode()
    ctrl.exitInitializationMode()
    ctrl.doStep(0.0, STEP)
    ctrl.doStep(STEP, STEP)
    assert not [m for status, m in ok.messages if status == 3]
    ctrl.freeInstance()


def run_plant_open(tmp_path, supply, ticks):
    """The plant FMU with the extension's valve wide open from rest: the steps taken, and the
    logger's error messages."""
    logged = Logged()
    plant, pr, _ = slave("plant", tmp_path, logged)
    plant.setupExperiment(startTime=0.0)
    plant.enterInitializationMode()
    plant.setReal([pr["supply_pressure_Pa"]], [supply])
    plant.exitInitializationMode()
    plant.setReal([pr["valve_extension"]], [1.0])
    taken, status = 0, 0
    for k in range(ticks):
        try:
            plant.doStep(k * STEP, STEP)
        except FMICallException as e:
            status = e.status
            break
        taken += 1
    plant.freeInstance()
    return taken, status, [m for s, m in logged.messages if s == 3]


def test_plant_step_past_the_domain(tmp_path):
    """At 20 000 bar (the end stops cannot hold the piston) the telescope runs past its stroke
    end: that step is fmi2Error with the plant's message; at the published 190 bar the same
    0.5 s of steps succeed (the control)."""
    taken, status, errors = run_plant_open(tmp_path / "high", 2e9, 500)
    print("logged:", errors)
    assert taken < 500 and status == 3
    assert errors and "the plant left the model's domain" in errors[-1] and "`x3`" in errors[-1]
    taken, status, errors = run_plant_open(tmp_path / "published", 190e5, 500)
    assert (taken, status, errors) == (500, 0, [])


def test_misuse_is_refused_with_a_message(tmp_path):
    """Another model's GUID refuses to instantiate, and a step that is not a whole number of
    sample times is fmi2Error, each with its reason logged; the controls (the FMU's own GUID, a
    step of two sample times) succeed."""
    path = fmu("plant")
    md = fmpy.read_model_description(path)
    unzipped = fmpy.extract(path, unzipdir=str(tmp_path / "plant"))
    logged = Logged()
    wrong = FMU2Slave(guid="{00000000-0000-0000-8000-000000000000}", unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
    with pytest.raises(Exception):
        wrong.instantiate(callbacks=logged.callbacks)
    assert any("is not one of this binary's" in m for s, m in logged.messages if s == 3), logged.messages
    logged = Logged()
    plant, _, _ = slave("plant", tmp_path / "own", logged)
    plant.setupExperiment(startTime=0.0)
    plant.enterInitializationMode()
    plant.exitInitializationMode()
    plant.doStep(0.0, 2 * STEP)
    with pytest.raises(FMICallException):
        plant.doStep(2 * STEP, 1.5 * STEP)
    errors = [m for s, m in logged.messages if s == 3]
    assert len(errors) == 1 and "whole number of controller periods" in errors[0]
    plant.freeInstance()


def stepping(kind, tmp_path, booleans=None):
    """An initialized slave of `kind` (Boolean parameters set), its value references and
    output names."""
    s, refs, md = slave(kind, tmp_path)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for name, value in (booleans or {}).items():
        s.setBoolean([refs[name]], [value])
    s.exitInitializationMode()
    return s, refs, [v.name for v in md.modelVariables if v.causality == "output"]


def steps(s, refs, outs, k0, k1, inputs=None):
    """Points k0 … k1 − 1: at each, the inputs `inputs(t)` set, the outputs read, one step; the
    rows read."""
    rows = []
    for k in range(k0, k1):
        if inputs:
            given = inputs(k * STEP)
            s.setReal([refs[n] for n in given], list(given.values()))
        rows.append(s.getReal([refs[n] for n in outs]))
        s.doStep(k * STEP, STEP)
    return np.array(rows)


# Inputs that keep each kind busy: the plant's lift valve swept, the controller fed its
# resting measurement (its reference, the demo, moves), the closed loop none.
STATE_INPUTS = {
    "plant": lambda t: {"valve_lift": 0.4 * np.sin(2 * np.pi * t), "valve_extension": 0.2},
    "controller": None,
    "closed-loop": None,
}


@pytest.mark.parametrize("kind", ["closed-loop", "plant", "controller"])
def test_state_saved_and_restored(kind, tmp_path):
    """Run to 0.3 s, save the state, run to 0.6 s recording every output, restore, run to 0.6 s
    again: the same rows bit for bit. The negative control: the next 0.3 s without restoring
    differ from the recorded ones."""
    s, refs, outs = stepping(kind, tmp_path)
    inputs = STATE_INPUTS[kind]
    steps(s, refs, outs, 0, 300, inputs)
    state = s.getFMUstate()
    first = steps(s, refs, outs, 300, 600, inputs)
    s.setFMUstate(state)
    again = steps(s, refs, outs, 300, 600, inputs)
    # Restored twice from one state: the state is kept, not consumed.
    s.setFMUstate(state)
    twice = steps(s, refs, outs, 300, 600, inputs)
    # Serialized to bytes and read back (in another instance too, fresh, before initialization).
    data = s.serializeFMUstate(state)
    s.freeFMUstate(state)
    state = s.deSerializeFMUstate(data)
    s.setFMUstate(state)
    serialized = steps(s, refs, outs, 300, 600, inputs)
    logged = Logged()
    other, other_refs, _ = slave(kind, tmp_path / "other", logged)
    other.setupExperiment(startTime=0.0)
    moved = other.deSerializeFMUstate(data)
    other.setFMUstate(moved)
    elsewhere = steps(other, other_refs, outs, 300, 600, inputs)
    other.freeFMUstate(moved)
    with pytest.raises(FMICallException):
        other.deSerializeFMUstate(data[:-8])
    errors = [m for st, m in logged.messages if st == 3]
    assert len(errors) == 1 and "does not fit this FMU" in errors[0], errors
    other.freeInstance()
    assert largest_relative(serialized, first) == 0.0 and largest_relative(elsewhere, first) == 0.0
    s.freeFMUstate(state)
    later = steps(s, refs, outs, 600, 900, inputs)
    s.terminate()
    s.freeInstance()
    print(f"{kind}: restored run against the first, largest relative difference "
          f"{largest_relative(again, first):.3e}; not restored {largest_relative(later, first):.3e}")
    assert largest_relative(again, first) == 0.0 and largest_relative(twice, first) == 0.0
    assert largest_relative(later, first) > 1e-6


def test_closed_loop_follows_a_reference_given_as_inputs(tmp_path, joint_simulated):
    """The closed-loop FMU in joint mode fed the joint demo through its reference inputs
    (`demo_reference` off), computed here from the model file's sines, runs as `vdcgen simulate
    --motion joint`; the demo built in agrees bit for bit; the reference 1 ms late is caught."""
    header, data = joint_simulated
    reference = joint_demo("closed-loop")

    def run(name, booleans, inputs):
        s, refs, outs = stepping("closed-loop", tmp_path / name, booleans)
        rows = steps(s, refs, outs, 0, TICKS, inputs)
        s.terminate()
        s.freeInstance()
        return outs, rows

    outs, given = run("given", {"cartesian": False, "demo_reference": False}, reference)
    cols = [header.index(n) for n in outs]
    worst = largest_relative(given, data[:, cols])
    # Measured 2026-12-25: 2.8e-9 relative at most, as for the controller FMU fed the same way
    # (numpy's sines against libm's, carried on by the loop); the tolerance 1e-8.
    print(f"closed loop, reference as inputs, against vdcgen simulate --motion joint: {worst:.3e}")
    assert worst <= 1e-8
    _, built_in = run("demo", {"cartesian": False}, None)
    assert largest_relative(built_in, data[:, cols]) <= TOLERANCE
    _, late = run("late", {"cartesian": False, "demo_reference": False}, lambda t: reference(t - STEP))
    assert largest_relative(late, data[:, cols]) > 1e-6


def test_state_restored_after_reset(tmp_path):
    """A state saved while stepping and restored after fmi2Reset (no run left: it is built
    again from the saved parameters) goes on as it did, bit for bit; with a parameter changed
    before the reset, the saved one is back. The control: stepping the reset FMU from 0 after
    initialization again is another run."""
    s, refs, outs = stepping("closed-loop", tmp_path, {"cartesian": False})
    steps(s, refs, outs, 0, 300)
    state = s.getFMUstate()
    first = steps(s, refs, outs, 300, 600)
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([refs["supply_pressure_Pa"]], [150e5])
    s.setFMUstate(state)
    again = steps(s, refs, outs, 300, 600)
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    fresh = steps(s, refs, outs, 0, 300)
    s.freeFMUstate(state)
    s.freeInstance()
    assert largest_relative(again, first) == 0.0
    assert largest_relative(fresh, first) > 1e-6


def test_state_of_another_fmu_is_refused(tmp_path):
    """The plant's state given to the controller is fmi2Error with the reason logged, and the
    controller's own state (the control) is taken."""
    plant, _, _ = stepping("plant", tmp_path / "p")
    foreign = plant.getFMUstate()
    logged = Logged()
    ctrl, _, _ = slave("controller", tmp_path / "c", logged)
    ctrl.setupExperiment(startTime=0.0)
    ctrl.enterInitializationMode()
    ctrl.exitInitializationMode()
    own = ctrl.getFMUstate()
    ctrl.setFMUstate(own)
    with pytest.raises(FMICallException):
        ctrl.setFMUstate(foreign)
    errors = [m for s, m in logged.messages if s == 3]
    assert len(errors) == 1 and "it belongs to another FMU" in errors[0], errors
    ctrl.freeFMUstate(own)
    ctrl.freeInstance()
    plant.freeFMUstate(foreign)
    plant.freeInstance()
