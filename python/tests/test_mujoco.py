"""`vdcgen export mjcf` checked by MuJoCo, an independent physics engine that shares no code with
vdcgen: the exported crane, held at home by the cylinder forces vdcgen computes there, stays at
home; driven open loop by the forces of `vdcgen trajectory`, it follows vdcgen's motion. Each
check has a negative control that shows it can fail (a body 10 % heavier, forces of the wrong
sign). Run with pytest; needs the `mujoco` package and the built vdcgen program (VDCGEN_BIN)."""

import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

# .ci/run sets VDCGEN_REQUIRE_MUJOCO: there a missing package is a failure, not a skip.
if os.environ.get("VDCGEN_REQUIRE_MUJOCO"):
    import mujoco
else:
    mujoco = pytest.importorskip("mujoco")

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "model.yaml"
MODELS = [MODEL] + sorted((ROOT / "tests" / "models").glob("*.yaml")) + sorted((ROOT / "benches" / "models").glob("*.yaml"))
# Models the exporter refuses, with the reason (checked: the refusal is the clear error, exit 2).
REFUSED = {"point_loads.yaml": "point masses only"}


def cli():
    """The built `vdcgen` program: $VDCGEN_BIN, else target/release, else target/debug."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for c in [os.environ.get("VDCGEN_BIN"), target / "release" / "vdcgen", target / "debug" / "vdcgen"]:
        if c and pathlib.Path(c).is_file():
            return str(c)
    pytest.skip("the vdcgen program is not built (cargo build --release, or set VDCGEN_BIN)")


def export(model, tmp_path):
    xml = tmp_path / (model.stem + ".xml")
    subprocess.run([cli(), "export", "mjcf", "--model", str(model), "-o", str(xml)], check=True, capture_output=True)
    return mujoco.MjModel.from_xml_path(str(xml))


def text(m, name):
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TEXT, name)
    a = m.text_adr[i]
    return bytes(m.text_data[a : a + m.text_size[i] - 1]).decode()


def vdcgen_eval(model, theta):
    args = [cli(), "eval", "--model", str(model), "--theta", ",".join(repr(float(x)) for x in theta), "--json"]
    return json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)


class Crane:
    """An exported model in MuJoCo with vdcgen's coordinates located (qpos and dof addresses)."""

    def __init__(self, m):
        self.m, self.d = m, mujoco.MjData(m)
        self.coordinates = text(m, "vdcgen.coordinates").split()
        self.end_effector = text(m, "vdcgen.end_effector")
        joints = [m.joint(c) for c in self.coordinates]
        self.qpos = [int(m.jnt_qposadr[j.id]) for j in joints]
        self.dofs = [int(m.jnt_dofadr[j.id]) for j in joints]
        mujoco.mj_resetDataKeyframe(m, self.d, 0)
        mujoco.mj_forward(m, self.d)

    def theta(self):
        return self.d.qpos[self.qpos].copy()

    def tcp(self):
        """The end effector's origin in vdcgen's world frame W (the body `vdcgen.world`, turned
        in MuJoCo's world so that gravity points along −z)."""
        mujoco.mj_kinematics(self.m, self.d)
        w = self.m.body("vdcgen.world").id
        rot = self.d.xmat[w].reshape(3, 3)
        return rot.T @ (self.d.site_xpos[self.m.site(self.end_effector).id] - self.d.xpos[w])

    def equality_violation(self):
        eq = self.d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        return float(np.max(np.abs(self.d.efc_pos[eq]), initial=0.0))

    def set_rates(self, theta_dot):
        """The coordinates' rates, and the passive joints' rates that keep every loop closed
        (least squares on the closures' Jacobian: zero constraint velocity)."""
        m, d = self.m, self.d
        m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        eq = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        jac = d.efc_J.reshape(d.nefc, m.nv)[eq]
        passive = [k for k in range(m.nv) if k not in self.dofs]
        rhs = -jac[:, self.dofs] @ np.asarray(theta_dot)
        d.qvel[self.dofs] = theta_dot
        d.qvel[passive] = np.linalg.lstsq(jac[:, passive], rhs, rcond=None)[0]


def heavier(m, body, factor=1.1):
    """The negative control's perturbation: one body's mass and inertia times `factor`."""
    b = m.body(body + ".inertia").id
    m.body_mass[b] *= factor
    m.body_inertia[b] *= factor


def settle_at_home(m, forces, seconds=0.1):
    """From home at rest, `seconds` under constant `forces`: the largest coordinate acceleration
    and drift from home at the end."""
    c = Crane(m)
    home = c.theta()
    c.d.ctrl[:] = forces
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, c.d)
    mujoco.mj_forward(m, c.d)
    return float(np.max(np.abs(c.d.qacc[c.dofs]))), float(np.max(np.abs(c.theta() - home)))


def home_forces(model, m):
    c = Crane(m)
    out = vdcgen_eval(model, c.theta())
    return np.array(out["actuator_forces"] + out["actuator_torques"])


@pytest.mark.parametrize("model", MODELS, ids=lambda p: p.name)
def test_home_is_held_by_vdcgens_home_forces(model, tmp_path):
    if model.name in REFUSED:
        xml = tmp_path / "refused.xml"
        r = subprocess.run([cli(), "export", "mjcf", "--model", str(model), "-o", str(xml)], capture_output=True, text=True)
        assert r.returncode == 2 and REFUSED[model.name] in r.stderr and not xml.exists(), r.stderr
        return
    m = export(model, tmp_path)
    forces = home_forces(model, m)
    assert m.nu == len(forces)
    acc, drift = settle_at_home(m, forces)
    # Measured over the 10 models (MuJoCo 4.2.0, RK4, 0.2 ms): accelerations ≤ 4.3e-7 (rad/s²,
    # m/s²) and drift ≤ 3.0e-9 (rad, m) after 0.1 s; at the very first instant the soft closures
    # (impedance 0.9999) leave up to 9.0e-3 until their violation settles (docs/mujoco.md).
    assert acc < 5e-6 and drift < 3e-8, (acc, drift)
    # Negative control: the forces of the wrong sign drop the crane (measured after 0.1 s on
    # every model: accelerations ≥ 4.2, drift ≥ 0.021 rad).
    acc, drift = settle_at_home(m, -forces)
    assert acc > 1e-1 and drift > 1e-3, (acc, drift)


def test_a_heavier_body_is_not_held(tmp_path):
    m = export(MODEL, tmp_path)
    forces = home_forces(MODEL, m)
    heavier(m, "end_object")
    acc, drift = settle_at_home(m, forces)
    # Measured: after 0.1 s the crane with a 10 % heavier end object has drifted by 3.1 mrad
    # and still accelerates at 0.69 rad/s².
    assert acc > 1e-3 and drift > 1e-4, (acc, drift)


def trajectory(model, tmp_path, duration):
    out = tmp_path / "trajectory.csv"
    subprocess.run(
        [cli(), "trajectory", "--model", str(model), "--duration", str(duration), "--no-plot", "-o", str(out)],
        check=True,
        capture_output=True,
    )
    with open(out) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    header, data = rows[0], np.array(rows[1:], float)
    return header, data


def follow(m, header, data, model, seconds=0.5, sign=1.0, every=0.01):
    """MuJoCo driven open loop by the trajectory's forces (linear between samples, taken at the
    middle of each step), from the motion's initial state and rates: the largest TCP distance
    to vdcgen's TCP at the trajectory's coordinates (every `every` s), the largest coordinate
    error and the largest closure violation."""
    c = Crane(m)
    n = len(c.coordinates)
    # The actuators' columns in vdcgen's order: cylinder forces (of a `count: n` group its total;
    # `force_{name}_each_N` is one cylinder's), then drive torques.
    cols = [i for i, h in enumerate(header) if h.startswith(("force_", "torque_")) and not h.endswith("_each_N")]
    assert len(cols) == m.nu, (header, m.nu)
    t, theta, forces = data[:, 0], data[:, 1 : 1 + n], data[:, cols]
    names = [h.removesuffix("_rad").removesuffix("_m") for h in header[1 : 1 + n]]
    assert names == c.coordinates, (names, c.coordinates)
    # The motion starts at home (the reference motion is from home): qpos0, loops closed.
    assert np.allclose(c.theta(), theta[0], atol=1e-12, rtol=0)
    c.set_rates(data[0, 1 + n : 1 + 2 * n])
    dt = m.opt.timestep
    stride = int(round(every / dt))
    tcp_error = coordinate_error = violation = 0.0
    for k in range(int(round(seconds / dt)) + 1):
        if k % stride == 0:
            i = int(round(c.d.time / (t[1] - t[0])))
            want = vdcgen_eval(model, theta[i])["frames"][c.end_effector]["position"]
            tcp_error = max(tcp_error, float(np.linalg.norm(c.tcp() - want)))
            coordinate_error = max(coordinate_error, float(np.max(np.abs(c.theta() - theta[i]))))
        mid = c.d.time + dt / 2
        c.d.ctrl[:] = [sign * np.interp(mid, t, forces[:, j]) for j in range(forces.shape[1])]
        mujoco.mj_step(m, c.d)
        violation = max(violation, c.equality_violation())
    return tcp_error, coordinate_error, violation


@pytest.mark.parametrize("model", [p for p in MODELS if p.name not in REFUSED], ids=lambda p: p.name)
def test_mujoco_follows_vdcgens_motion_under_its_forces(model, tmp_path):
    header, data = trajectory(model, tmp_path, 0.6)
    tcp, theta, violation = follow(export(model, tmp_path), header, data, model)
    # Measured over 0.5 s of each model's reference motion: TCP within 2.0e-7 m (model.yaml
    # 4.1e-8 m), coordinates within 4.3e-7 (rad, m), closures violated by at most 5.2e-8 m (the
    # task asked for 1 mm at the TCP).
    assert tcp < 2e-6 and theta < 5e-6 and violation < 5e-7, (tcp, theta, violation)


def test_a_wrong_model_or_wrong_forces_do_not_follow(tmp_path):
    header, data = trajectory(MODEL, tmp_path, 0.6)
    # Negative controls: a 10 % heavier end object (measured: 0.13 m off after 0.5 s), forces of
    # the wrong sign (measured: 28 mm off after 0.05 s).
    m = export(MODEL, tmp_path)
    heavier(m, "end_object")
    tcp, _, _ = follow(m, header, data, MODEL)
    assert tcp > 1e-2, tcp
    tcp, _, _ = follow(export(MODEL, tmp_path), header, data, MODEL, seconds=0.05, sign=-1.0)
    assert tcp > 1e-3, tcp


def test_a_drive_turned_the_wrong_way_does_not_follow(tmp_path):
    # The forestry crane's rotator counts the other way (sign −1, so its motor's gear is −1):
    # with the gear flipped the rotator's coordinate is off by 0.16 rad after 0.5 s (measured;
    # the slew's flipped: 0.12 rad, its TCP 0.34 m), against 4.3e-7 exported as is.
    model = ROOT / "tests" / "models" / "forestry_crane.yaml"
    header, data = trajectory(model, tmp_path, 0.6)
    for drive in ["rotator", "slew"]:
        m = export(model, tmp_path)
        m.actuator_gear[m.actuator(drive).id][0] *= -1
        _, theta, _ = follow(m, header, data, model)
        assert theta > 1e-2, (drive, theta)
