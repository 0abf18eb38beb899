"""The second pass of the Python package: the closed-loop simulation against `vdcgen simulate`,
runtime parameters against an edited model file, the controller configuration against an edited
`controller:` section, the GIL released during a batch, and the type stubs."""

import csv
import json
import math
import pathlib
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import vdcgen

from test_vdcgen import MODEL, ROOT, cli, cli_eval, states

# (Python keyword arguments, the same options on the command line)
RUNS = [
    (dict(motion="joint", duration=1.0), ["--motion", "joint", "--duration", "1"]),
    (dict(motion="cartesian", duration=0.8, noise=True, adaptation=False),
     ["--motion", "cartesian", "--duration", "0.8", "--noise", "--no-adaptation"]),
    (dict(motion="joint", duration=0.5, controller="feedforward", uncertainty="none", damping=True,
          plant_step=5e-4),
     ["--motion", "joint", "--duration", "0.5", "--controller", "feedforward", "--uncertainty", "none",
      "--damping", "--plant-step", "0.0005"]),
]


def cli_simulate(args, tmp_path, model=MODEL):
    """`vdcgen simulate --json --output` on `args`: the summary and the CSV's columns."""
    out = tmp_path / "run.csv"
    cmd = [cli(), "simulate", "--model", str(model), "--json", "--output", str(out)] + args
    summary = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    # Rust prints the shortest text that reads back to the same double: float() is exact.
    columns = {name: np.array([float(r[j]) for r in rows[1:]]) for j, name in enumerate(rows[0])}
    return summary, columns


def assert_same_run(got, summary, columns):
    names = [k for k in got if k not in ("summary", "controller_state")]
    assert names == list(columns), "the column names and their order are the CSV's"
    for name in names:
        np.testing.assert_array_equal(got[name], columns[name], err_msg=name)
    want = {k: v for k, v in summary.items() if k != "real_time_factor"}
    have = {k: v for k, v in got["summary"].items() if k not in ("real_time_factor", "ticks")}
    assert have == want
    assert got["summary"]["ticks"] == len(columns["time_s"])


@pytest.mark.parametrize("kwargs,args", RUNS)
def test_simulate_equals_the_cli(kwargs, args, tmp_path):
    # The same library function on the same options: measured bit-identical in every column and
    # every summary value (the wall-clock real-time factor aside).
    summary, columns = cli_simulate(args, tmp_path)
    for m in (vdcgen.Model(MODEL), vdcgen.generated):  # both run the loop with the model's engines
        assert_same_run(m.simulate(**kwargs), summary, columns)
    # Negative control: another option changes the run, so the comparison can fail.
    other = dict(kwargs, adaptation=not kwargs.get("adaptation", True), noise=not kwargs.get("noise", False))
    assert not np.array_equal(vdcgen.generated.simulate(**other)["force_lift_N"], columns["force_lift_N"])


def test_simulate_a_sampled_motion_equals_the_cli_on_its_csv(tmp_path):
    m = vdcgen.generated
    t = np.arange(0.0, 0.6, 0.01)
    th, td, tdd = m.reference(t)
    # The motion file in the simulation's own column names (time, θ, θ̇, θ̈ of each coordinate).
    names = [k for k in m.simulate("joint", duration=0.001) if k != "summary"]
    per = [names[1 + 4 * j:4 + 4 * j] for j in range(len(m.coordinates))]
    motion = tmp_path / "motion.csv"
    with open(motion, "w") as f:
        f.write(",".join(["time_s"] + [c for p in per for c in p]) + "\n")
        for k in range(len(t)):
            f.write(",".join(repr(float(x)) for x in [t[k]] + [v[k, j] for j in range(3) for v in (th, td, tdd)]) + "\n")
    summary, columns = cli_simulate(["--motion", str(motion), "--duration", "0.6"], tmp_path)
    got = m.simulate((t, th, td, tdd), duration=0.6)
    summary["motion"] = "samples"  # the CLI names its file
    assert_same_run(got, summary, columns)
    # The file itself read by the package: the same run, named by its path.
    assert m.simulate(motion, duration=0.6)["summary"]["tcp_error_rms_mm"] == summary["tcp_error_rms_mm"]


def test_simulate_options_and_errors():
    m = vdcgen.generated
    r = m.simulate("joint", duration=0.05, states=True)
    c = m.controller("joint")
    assert r["controller_state"].shape == (50, c._c.size("state"))
    assert np.isfinite(r["controller_state"]).all()
    for bad, match in [(dict(controller="pid"), "controller `pid`"), (dict(uncertainty="x"), "uncertainty"),
                       (dict(duration=-1), "duration"), (dict(damping=[1.0]), "damping"),
                       (dict(motion="no-such.csv"), "no-such.csv")]:
        with pytest.raises(ValueError, match=match):
            m.simulate(**{"motion": "joint", "duration": 0.01, **bad})
    # A plant step that does not divide the sample time: a plant configuration error, before
    # anything runs; a run the machine cannot finish is refused the same way.
    with pytest.raises(vdcgen.ConfigError, match="plant step"):
        m.simulate("joint", duration=0.01, plant_step=3e-4)
    with pytest.raises(vdcgen.ConfigError, match="plant steps"):
        m.simulate("joint", duration=1e9)
    with pytest.raises(vdcgen.ConfigError, match="values a simulation"):
        m.simulate("joint", duration=3000.0)


def counter_during(work):
    """Iterations per second of a loop in another Python thread while `work()` runs here."""
    count, stop = [0], threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    th = threading.Thread(target=spin)
    th.start()
    time.sleep(0.05)
    before, start = count[0], time.perf_counter()
    work()
    rate = (count[0] - before) / (time.perf_counter() - start)
    stop.set()
    th.join()
    return rate


def test_the_numeric_loops_release_the_gil():
    # While a call holds the GIL the other thread runs only at the call's two ends (at most a
    # switch interval, 5 ms, each), so its rate falls with the call's length; released, it runs
    # throughout. Measured: see the printed rates (the report).
    m = vdcgen.Model(MODEL)
    theta, td, tdd = states(m, 300_000, seed=4)
    big = list(np.random.default_rng(0).integers(0, 2**62, 3_000_000))
    held = counter_during(lambda: sorted(big))  # negative control: list.sort of ints never leaves C
    forces = counter_during(lambda: m.forces(theta, td, tdd))
    loop = counter_during(lambda: vdcgen.generated.simulate("joint", duration=5.0))
    print(f"\nother thread's loop: {held:.3g}/s during sort (GIL held), {forces:.3g}/s during forces, "
          f"{loop:.3g}/s during simulate")
    assert forces > 10 * held and loop > 10 * held


def test_models_in_threads_run_in_parallel_and_agree():
    theta, td, tdd = states(vdcgen.generated, 20_000, seed=6)
    want = vdcgen.Model(MODEL).forces(theta, td, tdd)
    got = {}

    def work(k):
        # Its own model (the generic engine) and the shared compiled-in one, from this thread.
        got[k] = vdcgen.Model(MODEL).forces(theta, td, tdd)
        got[k, "generated"] = vdcgen.generated.forces(theta[:10])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(3):
        np.testing.assert_array_equal(got[k], want)
        np.testing.assert_array_equal(got[k, "generated"], vdcgen.generated.forces(theta[:10]))


RUNTIME = "runtime_parameters:\n  bodies: [tilt_link]\n"
TILT_LINK = re.compile(r"  - name: tilt_link.*?(?=  - name: )", re.S)


def edited_tilt_link(mass, com, inertia):
    return ("  - name: tilt_link\n    frame: B12\n"
            f"    mass: {mass!r}\n    com: [{', '.join(repr(x) for x in com)}]\n"
            f"    inertia: [{', '.join('[' + ', '.join(repr(x) for x in row) + ']' for row in inertia)}]\n")


def test_runtime_parameters_equal_an_edited_model_file(tmp_path):
    text = MODEL.read_text()
    variant = tmp_path / "runtime.yaml"
    variant.write_text(text + "\n" + RUNTIME)
    m = vdcgen.Model(variant)
    names = m.parameter_names
    assert names[:4] == ["tilt_link.mass", "tilt_link.com.x", "tilt_link.com.y", "tilt_link.com.z"]
    assert len(names) == 13
    defaults = m.default_parameters
    np.testing.assert_array_equal(m.parameters, defaults)
    # A heavier tilt link with its centre of mass moved and another (symmetric) inertia.
    mass, com = 41.5, [0.65, 0.2, 0.01]
    inertia = [[1.5, -2.6, 0.01], [-2.6, 7.0, 0.002], [0.01, 0.002, 8.0]]
    values = np.array([mass] + com + [x for row in inertia for x in row])
    m.set_parameters(values)
    np.testing.assert_array_equal(m.parameters, values)
    edited = tmp_path / "edited.yaml"
    edited.write_text(TILT_LINK.sub(edited_tilt_link(mass, com, inertia), text, count=1))
    fresh = vdcgen.Model(edited)
    theta, td, tdd = states(m, 100, seed=5)
    a, b = m.forces(theta, td, tdd), fresh.forces(theta, td, tdd)
    # Measured: worst |a − b| / max|b| = 0 (bit-identical: the same numbers enter the one
    # recursion, as a parameter or folded); bound 1e-12 relative.
    assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    want = cli_eval(theta[0], "--engine", "generic", "--theta-dot", ",".join(map(repr, map(float, td[0]))),
                    "--theta-ddot", ",".join(map(repr, map(float, tdd[0]))), model=edited)
    got = m.evaluate(theta[0], td[0], tdd[0])
    np.testing.assert_allclose(got["actuator_forces"], want["actuator_forces"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(m.forward_dynamics(theta, td, a), tdd, rtol=0, atol=1e-10)
    # Negative control: the model's own parameters give other forces.
    assert np.abs(vdcgen.Model(variant).forces(theta, td, tdd) - b).max() > 1.0
    # By name (the others keep their values in force), and back to the defaults.
    m.set_parameters({"tilt_link.mass": 50.0}, tilt_link__com__x=0.7)
    p = m.parameters
    assert p[0] == 50.0 and p[1] == 0.7 and p[2] == com[1]
    m.set_parameters(defaults)
    np.testing.assert_array_equal(m.forces(theta, td, tdd), vdcgen.Model(variant).forces(theta, td, tdd))


def test_runtime_parameter_errors(tmp_path):
    variant = tmp_path / "runtime.yaml"
    variant.write_text(MODEL.read_text() + "\n" + RUNTIME)
    m = vdcgen.Model(variant)
    before = m.parameters
    with pytest.raises(vdcgen.DomainError, match="parameters has 3 values.* 13"):
        m.set_parameters([1.0, 2.0, 3.0])
    bad = before.copy()
    bad[5] = math.nan
    with pytest.raises(vdcgen.DomainError, match=r"parameters\[5\] \(tilt_link.inertia.xy\) is not finite"):
        m.set_parameters(bad)
    with pytest.raises(vdcgen.DomainError, match="no runtime parameter `payload.mass`"):
        m.set_parameters(payload__mass=3.0)
    np.testing.assert_array_equal(m.parameters, before)
    # The compiled-in model declares none: only the empty set is accepted.
    assert vdcgen.generated.parameter_names == []
    vdcgen.generated.set_parameters([])
    with pytest.raises(vdcgen.DomainError, match="expected 0"):
        vdcgen.generated.set_parameters([1.0])


def ticks(controller, model, count=20):
    """The commands of `count` ticks towards a reference offset from home."""
    meas = controller.resting_measurement(model.home)
    ref = {"theta": model.home + np.array([0.02, -0.01, 0.005]), "theta_dot": [0.01, 0.0, 0.0]}
    return np.array([controller.step(meas, ref) for _ in range(count)])


def test_controller_configuration_equals_an_edited_controller_section(tmp_path):
    text = MODEL.read_text()
    edited_text = text.replace("joint_gain: { theta1: 3, theta2: 3, x3: 3 }", "joint_gain: { theta1: 4, theta2: 2.5, x3: 3 }")
    edited_text = edited_text.replace("position_gain: 5e-3            # §4 k_x lift", "position_gain: 7e-3")
    edited_text = edited_text.replace("gain: 5                          # §4 K_A", "gain: 6 # K_A")
    assert edited_text.count("7e-3") == 1 and "gain: 6 # K_A" in edited_text
    edited = tmp_path / "edited.yaml"
    edited.write_text(edited_text)
    fresh = vdcgen.Model(edited)
    for base in (vdcgen.Model(MODEL), vdcgen.generated):
        default_config = base.controller().config()
        c = base.controller(joint_gain=[4, 2.5, 3], body_gain=6)
        pg = c.config()["position_gain"].copy()
        pg[[x["name"] for x in base.check()["cylinders"]].index("lift")] = 7e-3
        c.configure(position_gain=pg)
        want = fresh.controller().config()
        got = c.config()
        assert got.keys() == want.keys()
        for k in want:
            np.testing.assert_array_equal(got[k], want[k], err_msg=k)
        # The configured controller runs as the one read from the edited file (bit-identical).
        np.testing.assert_array_equal(ticks(c, base), ticks(vdcgen.Model(edited).controller(), fresh))
        # Negative control: the model's configuration gives other commands.
        assert not np.array_equal(ticks(base.controller(), base), ticks(fresh.controller(), fresh))
        assert not np.array_equal(default_config["joint_gain"], got["joint_gain"])


def test_controller_configuration_errors():
    c = vdcgen.generated.controller()
    before = c.config()
    c.configure(before)  # the model's own configuration passes every check
    cases = [
        (dict(joint_gain=[1.0, 2.0]), "`joint_gain` has 2 values, expected 3"),
        (dict(jiont_gain=1.0), "no `jiont_gain`"),
        (dict(joint_gain=-1.0), r"`joint_gain`\[0\] must not be negative"),
        (dict(sample_time=0.0), r"`sample_time`\[0\] must be positive"),
        (dict(adapt=0.5), "`adapt`\\[0\\] is a switch"),
        (dict(force_gain=math.nan), "not finite"),
        (dict(body_initial=100.0), "`body_initial`.* is outside its bounds"),
    ]
    for kwargs, match in cases:
        with pytest.raises(vdcgen.ConfigError, match=match):
            c.configure(**kwargs)
        with pytest.raises(ValueError):
            vdcgen.generated.controller(**kwargs)
    after = c.config()
    for k in before:
        np.testing.assert_array_equal(after[k], before[k])


def test_stubs_cover_the_api():
    stubs = (ROOT / "python" / "vdcgen" / "__init__.pyi").read_text()
    for cls in (vdcgen.Model, vdcgen.Controller):
        for name in dir(cls):
            if not name.startswith("_"):
                assert re.search(rf"def {name}\(", stubs), f"{cls.__name__}.{name} is not in the stubs"
    for name in vdcgen.__all__:
        assert re.search(rf"^(class |def )?{name}\b", stubs, re.M), name


def test_closed_loop_example(tmp_path):
    """The closed-loop example runs (its figure only if matplotlib is installed)."""
    import sys

    out = tmp_path / "loop.png"
    script = ROOT / "python" / "examples" / "closed_loop.py"
    r = subprocess.run([sys.executable, str(script), str(MODEL), str(out), "0.5"], capture_output=True, text=True,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "TCP error RMS" in r.stdout
