"""Plots the cylinder forces along the model's reference motion (matplotlib, optional).

    python python/examples/reference_forces.py [model.yaml] [out.png]

Without a model file it uses the compiled-in model (vdcgen.generated).
"""

import sys

import numpy as np

import vdcgen

model = vdcgen.Model(sys.argv[1]) if len(sys.argv) > 1 else vdcgen.generated
out = sys.argv[2] if len(sys.argv) > 2 else "reference_forces.png"
t = np.linspace(0.0, 10.0, 2001)
theta, theta_dot, theta_ddot = model.reference(t)
forces = model.forces(theta, theta_dot, theta_ddot)  # (len(t), actuators), one call
print(f"{model.name}: {len(t)} states, peak |force| per actuator:",
      dict(zip(model.actuators, np.abs(forces).max(axis=0).round(1))))
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (pip install 'vdcgen[plot]'): no figure")
    sys.exit(0)
fig, ax = plt.subplots(figsize=(8, 4))
for name, f in zip(model.actuators, forces.T):
    ax.plot(t, f / 1e3, label=name)
ax.set_xlabel("t [s]")
ax.set_ylabel("force [kN] / torque [kN·m]")
ax.set_title(f"{model.name}: actuator outputs along the reference motion")
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
