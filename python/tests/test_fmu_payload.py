"""The payload as FMU parameters: the closed-loop FMU of model.yaml with `runtime_parameters:
{ bodies: [end_object] }`, its parameter `mass_end_object_kg` set 200 kg above the model's,
against `vdcgen simulate` of the model file with that mass written in (read and evaluated by
the generic evaluator: the mass goes through the model reader, not the FMU's parameters). The
controller does not know the payload: in the edited file its initial estimates and bounds of
that body are pinned, as factors, to the unedited model's values, so both controllers start
alike. The negative control: the FMU without the parameter set (the model's mass) differs.

`.ci/run` (its last section) exports that model's closed-loop FMU as payload-closed-loop.fmu into
VDCGEN_FMU_DIR (the model file it was built from is in the FMU, resources/model.yaml) and sets
VDCGEN_REQUIRE_PAYLOAD_FMU; without the FMU the test is skipped, unless that is set."""

import csv
import os
import pathlib
import re
import subprocess
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

FMU_DIR = os.environ.get("VDCGEN_FMU_DIR")
BIN = os.environ.get("VDCGEN_BIN")
PAYLOAD_FMU = pathlib.Path(FMU_DIR or ".") / "payload-closed-loop.fmu"
if os.environ.get("VDCGEN_REQUIRE_PAYLOAD_FMU"):
    assert FMU_DIR and BIN and PAYLOAD_FMU.exists(), f"{PAYLOAD_FMU} is required here"
pytestmark = pytest.mark.skipif(
    not (FMU_DIR and BIN and PAYLOAD_FMU.exists()),
    reason="VDCGEN_FMU_DIR/payload-closed-loop.fmu and VDCGEN_BIN not there (.ci/run makes them)")

DURATION = 3.0
STEP = 1e-3
TICKS = 3000
PAYLOAD = 200.0
RUNTIME = "runtime_parameters:\n  bodies: [end_object]\n"


def largest_relative(a, b):
    """The largest |a − b| / max(|a|, |b|) over all entries (0 where both are equal)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.maximum(np.abs(a), np.abs(b))
    diff = np.where(a == b, 0.0, np.abs(a - b) / np.where(scale > 0, scale, 1.0))
    return float(np.where(np.isnan(diff), np.inf, diff).max())


def body(text, name):
    """A body's mass, centre of mass and inertia rows as the model file writes them (plain
    numbers in model.yaml)."""
    block = text[text.index(f"- name: {name}"):]
    block = block[:block.index("\n\n")]
    number = r"(-?[0-9.eE+-]+)"
    mass = float(re.search(r"mass: " + number, block).group(1))
    com = [float(v) for v in re.search(r"com: \[([^\]]*)\]", block).group(1).split(",")]
    rows = re.findall(r"- \[([^\]]*)\]", block[block.index("inertia:"):])
    inertia = [[float(v) for v in r.split(",")] for r in rows[:3]]
    return mass, com, inertia


def vdc_parameters(m, r, i):
    """The 13 body parameters of docs/model-file.md (vdc-control.md §5), written out here."""
    x, y, z = r
    return [m, m * x, m * y, m * z, m * x * x, m * y * y, m * z * z,
            m * x * y - i[0][1], m * x * z - i[0][2], m * y * z - i[1][2], i[0][0], i[1][1], i[2][2]]


def edited_model(text, tmp_path):
    """The FMU's model file with the payload written into end_object's mass, the runtime
    parameters removed, and the controller's estimates of that body pinned to the unedited
    model's (the published 0.9 initial and [0.7, 1.3] bounds of its true values, as factors of
    the edited body's)."""
    assert RUNTIME in text
    mass, com, inertia = body(text, "end_object")
    block = text[text.index("- name: end_object"):]
    line = re.search(r"\n( *mass: [^\n]*)", block).group(1)
    assert text.count(line + "\n") == 1
    true, edited = vdc_parameters(mass, com, inertia), vdc_parameters(mass + PAYLOAD, com, inertia)
    assert all(a * b > 0 or a == b == 0 for a, b in zip(true, edited))
    factor = lambda f: [f * a / b if b != 0 else f for a, b in zip(true, edited)]  # noqa: E731
    fmt = lambda v: "[" + ", ".join(repr(x) for x in v) + "]"  # noqa: E731
    anchor = "    initial: 0.9                     # §4 θ̂_A(0) = 0.9·true\n"
    assert text.count(anchor) == 1
    override = (f"    overrides:\n      end_object: {{ initial: {fmt(factor(0.9))}, "
                f"bounds: [{fmt(factor(0.7))}, {fmt(factor(1.3))}] }}\n")
    out = text.replace(RUNTIME, "").replace(line + "\n", line.replace(repr(mass), repr(mass + PAYLOAD)) + "\n")
    out = out.replace(anchor, anchor + override)
    assert repr(mass + PAYLOAD) in out
    path = tmp_path / "payload_written.yaml"
    path.write_text(out)
    return path, mass


def test_payload_parameter_reproduces_the_model_with_it_written_in(tmp_path):
    with zipfile.ZipFile(PAYLOAD_FMU) as z:
        text = z.read("resources/model.yaml").decode()
    path, mass = edited_model(text, tmp_path)
    out = tmp_path / "sim.csv"
    subprocess.run([BIN, "simulate", "--model", str(path), "--duration", str(DURATION), "-o", str(out)],
                   check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array([[float(v) for v in r] for r in rows[1:]])
    md = fmpy.read_model_description(str(PAYLOAD_FMU))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    assert start["mass_end_object_kg"] == mass
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    cols = [header.index(n) for n in names]

    def run(start_values):
        r = fmpy.simulate_fmu(str(PAYLOAD_FMU), stop_time=DURATION, step_size=STEP, output_interval=STEP,
                              output=names, start_values=start_values)
        return np.column_stack([r[n][:TICKS] for n in names])

    worst = largest_relative(run({"mass_end_object_kg": mass + PAYLOAD}), data[:, cols])
    control = largest_relative(run({}), data[:, cols])
    # Measured 2026-12-25 (x86_64 Linux): 1.6e-9 relative at most over the 3000 ticks. Not
    # bit-identical as the unit test of the library is (tests/all/simulate/payload.rs): the
    # edited file pins the controller's estimates as factors, 0.9·θ/θ' times θ', which rounds
    # an ulp away from 0.9·θ, and the loop carries that on. The tolerance 5e-9.
    print(f"payload FMU against the model file with the payload written in: {worst:.3e}; "
          f"without the parameter: {control:.3e}")
    assert worst <= 5e-9
    assert control > 1e-4
