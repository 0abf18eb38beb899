"""Runs the closed loop (the VDC controller on the hydraulic plant) along the model's joint
reference motion and plots the tracking errors (matplotlib, optional).

    python python/examples/closed_loop.py [model.yaml] [out.png] [duration_s]

Without a model file it uses the compiled-in model (vdcgen.generated).
"""

import sys

import vdcgen

model = vdcgen.Model(sys.argv[1]) if len(sys.argv) > 1 else vdcgen.generated
out = sys.argv[2] if len(sys.argv) > 2 else "closed_loop.png"
duration = float(sys.argv[3]) if len(sys.argv) > 3 else 10.0
run = model.simulate("joint", duration=duration)
s = run["summary"]
print(f"{model.name}: {s['ticks']} ticks, TCP error RMS {s['tcp_error_rms_mm']:.2f} mm, "
      f"max {s['tcp_error_max_mm']:.2f} mm, real-time factor {s['real_time_factor']:.0f}")
# The columns are named as in `vdcgen simulate --output`: <coordinate>_rad (or _m) and _desired_.
names = [k for k in run if k.endswith("_desired_rad") or k.endswith("_desired_m")]
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (pip install 'vdcgen[plot]'): no figure")
    sys.exit(0)
fig, ax = plt.subplots(figsize=(8, 4))
for desired in names:
    actual = desired.replace("_desired", "")
    ax.plot(run["time_s"], run[actual] - run[desired], label=actual)
ax.set_xlabel("time (s)")
ax.set_ylabel("tracking error (rad or m)")
ax.set_title(f"{model.name}: VDC, joint reference motion")
ax.legend()
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
