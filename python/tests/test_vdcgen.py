"""The vdcgen Python package against the vdcgen program (`vdcgen eval --json`), itself and the
compiled-in model. Run with pytest from anywhere: the repository is located from this file."""

import json
import math
import os
import pathlib
import subprocess
import timeit

import numpy as np
import pytest

import vdcgen

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "model.yaml"


def cli():
    """The built `vdcgen` program: $VDCGEN_BIN, else target/release, else target/debug."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    candidates = [os.environ.get("VDCGEN_BIN"), target / "release" / "vdcgen", target / "debug" / "vdcgen"]
    for c in candidates:
        if c and pathlib.Path(c).is_file():
            return str(c)
    pytest.skip("the vdcgen program is not built (cargo build --release, or set VDCGEN_BIN)")


def cli_eval(theta, *extra, model=MODEL):
    args = [cli(), "eval", "--model", str(model), "--theta", ",".join(repr(float(x)) for x in theta), "--json"]
    out = subprocess.run(args + list(extra), check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def states(model, count, seed=1):
    """`count` states around home, inside the domain (small joint offsets, moderate rates)."""
    rng = np.random.default_rng(seed)
    n = len(model.coordinates)
    theta = model.home + rng.uniform(-0.05, 0.05, (count, n))
    return theta, rng.uniform(-0.3, 0.3, (count, n)), rng.uniform(-1.0, 1.0, (count, n))


@pytest.fixture(scope="module")
def model():
    return vdcgen.Model(MODEL)


def test_home_forces_equal_the_cli(model):
    # Both parse the same number text and run the same recursion: exact equality.
    want = cli_eval(model.home, "--engine", "generic")
    got = model.evaluate(model.home)
    assert got == want
    assert list(model.forces(model.home)) == want["actuator_forces"] + want["actuator_torques"]
    # Negative control: another state is not equal, so the comparison can fail.
    moved = model.home + np.array([0.01, 0.0, 0.0])
    assert model.evaluate(moved)["actuator_forces"] != want["actuator_forces"]
    # The generated engine (the CLI's default for the compiled-in model).
    assert vdcgen.generated.evaluate(vdcgen.generated.home) == cli_eval(vdcgen.generated.home)


def test_analyses_equal_the_cli(model):
    theta, td, tdd = (x[0] for x in states(model, 1))
    fmt = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
    want = cli_eval(theta, "--engine", "generic", "--theta-dot", fmt(td), "--theta-ddot", fmt(tdd),
                    "--derivatives", "--regressor")
    got = model.evaluate(theta, td, tdd, derivatives=True, regressor=True)
    assert got == want
    d = model.derivatives(theta, td, tdd)
    np.testing.assert_array_equal(d["mass_matrix"], want["mass_matrix"])
    r = model.regressor(theta, td, tdd)
    np.testing.assert_array_equal(r["matrix"], want["regressor"])


def test_linkage_and_pair_model_equals_the_cli():
    # The full excavator: a slew drive, twin boom cylinders (count: 2) and the bucket on a
    # four-bar linkage, through the package as through the program.
    path = ROOT / "tests" / "models" / "excavator_full.yaml"
    excavator = vdcgen.Model(path)
    theta, td, tdd = (x[0] for x in states(excavator, 1, seed=3))
    fmt = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
    want = cli_eval(theta, "--engine", "generic", "--theta-dot", fmt(td), "--theta-ddot", fmt(tdd),
                    "--derivatives", model=path)
    assert excavator.evaluate(theta, td, tdd, derivatives=True) == want
    assert len(want["actuator_forces"]) == 3 and len(want["actuator_torques"]) == 1
    assert excavator.evaluate(theta + 0.01, td, tdd)["actuator_forces"] != want["actuator_forces"]


def test_batched_equals_single_state(model):
    theta, td, tdd = states(model, 50)
    wrench = np.tile([10.0, -20.0, 30.0, 1.0, 2.0, -3.0], (50, 1))
    batch = model.forces(theta, td, tdd, wrench)
    assert batch.shape == (50, len(model.actuators))
    for k in range(50):
        np.testing.assert_array_equal(batch[k], model.forces(theta[k], td[k], tdd[k], wrench[k]))
    # Negative control: the rows differ, so a loop reading one row only would be caught.
    assert not np.array_equal(batch[0], batch[1])
    assert model.forces(theta[:1]).shape == (1, len(model.actuators))


def test_generic_equals_generated():
    g, m = vdcgen.generated, vdcgen.Model(MODEL)
    theta, td, tdd = states(m, 200, seed=2)
    a, b = m.forces(theta, td, tdd), g.forces(theta, td, tdd)
    # Measured: bit-identical (same recursion, same libm); the bound is 1e-12 relative.
    scale = np.abs(a).max()
    assert np.abs(a - b).max() <= 1e-12 * scale
    acc_a = m.forward_dynamics(theta, td, a)
    acc_b = g.forward_dynamics(theta, td, a)
    assert np.abs(acc_a - acc_b).max() <= 1e-12 * max(1.0, np.abs(acc_a).max())
    # Forward dynamics inverts the forces: θ̈ comes back (an independent route: the mass matrix
    # solve against the recursion). Negative control: other forces give other accelerations.
    # Measured worst 7.6e-14 rad/s² over these 200 states; tolerance ~130x that.
    np.testing.assert_allclose(acc_a, tdd, rtol=0, atol=1e-11)
    assert np.abs(m.forward_dynamics(theta, td, a * 1.01) - tdd).max() > 1e-3


def test_model_error_carries_the_located_message():
    path = ROOT / "tests" / "broken" / "bad_cylinder_name.yaml"
    with pytest.raises(vdcgen.ModelError) as e:
        vdcgen.Model(path)
    assert isinstance(e.value, ValueError)
    assert f"{path}:17:11" in str(e.value)
    assert "cylinders[0].name" in str(e.value)
    with pytest.raises(vdcgen.ModelError, match="no-such-file"):
        vdcgen.Model(ROOT / "no-such-file.yaml")


def test_domain_errors(model):
    theta = model.home.copy()
    td = np.zeros(3)
    td[1] = math.nan
    with pytest.raises(vdcgen.DomainError, match=r"theta_dot\[1\] is not finite \(NaN\)"):
        model.forces(theta, td)
    batch = np.tile(theta, (4, 1))
    batch[2, 0] = math.inf
    with pytest.raises(vdcgen.DomainError, match=r"state 2: theta\[0\] is not finite"):
        model.forces(batch)
    outside = theta.copy()
    outside[2] = 5.0
    words = r"coordinate `x3` = 5 m is outside its range \[0\.0000, 1\.1000\]"
    for m in (model, vdcgen.generated):
        with pytest.raises(vdcgen.DomainError, match=words):
            m.forces(outside)
    with pytest.raises(vdcgen.ShapeError, match="shape"):
        model.forces(np.zeros((2, 4)))


def test_check(model):
    c = model.check()
    assert c["model"] == "iha-manipulator"
    assert [x["name"] for x in c["coordinates"]] == model.coordinates
    assert c["warnings"] == []


def test_controller_step(model):
    for m in (model, vdcgen.generated):
        c = m.controller("joint")
        meas = c.resting_measurement(m.home)
        ref = {"theta": m.home}
        cmd = c.step(meas, ref)
        assert cmd.shape == (sum(n for _, _, n in c.slots("command")),)
        assert np.isfinite(cmd).all()
    bad = meas.copy()
    bad[0] = math.nan
    with pytest.raises(vdcgen.DomainError):
        c.step(bad, ref)


def test_reference_motion(model):
    t = np.linspace(0.0, 1.0, 5)
    th, td, tdd = model.reference(t)
    np.testing.assert_array_equal(th[0], model.home)
    assert model.forces(th, td, tdd).shape == (5, len(model.actuators))


def test_forces_timing_10000_states():
    """Prints the time of `forces` on 10 000 states as one array (no timed assertion)."""
    for m in (vdcgen.generated, vdcgen.Model(MODEL)):
        theta, td, tdd = states(m, 10_000, seed=3)
        m.forces(theta, td, tdd)
        runs = timeit.repeat(lambda: m.forces(theta, td, tdd), number=1, repeat=15)
        print(f"\n{m.engine}: forces on 10 000 states: median {np.median(runs) * 1e3:.2f} ms")


def test_example_script(tmp_path):
    """The example runs (its figure only if matplotlib is installed)."""
    import sys

    out = tmp_path / "forces.png"
    script = ROOT / "python" / "examples" / "reference_forces.py"
    r = subprocess.run([sys.executable, str(script), str(MODEL), str(out)], capture_output=True, text=True,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return
    assert out.stat().st_size > 0
