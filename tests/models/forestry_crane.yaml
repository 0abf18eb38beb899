# vdcgen test model: a FORESTRY CRANE (a forwarder's loader crane) — a slewing column turned
# by a drive about the world vertical, a lift boom (structure 1) and a jib (knuckle boom,
# structure 2) each turned by a cylinder in a closed triangle, the jib carrying TWO telescopic
# stages in series, and a rotator (a second drive) at the telescope tip carrying a grapple.
#
# Why it exists: it is the test model for `drives:` and for a `prismatic:` list, together and
# in 3D.
#   - Two drives with different conventions: the slew (q = θ, mounted with Rx(−90°) so that
#     its z axis is the world vertical y) and the rotator (q = 20° − θ, sign −1, mounted with
#     Rx(90°) on the outer telescope so that its z axis hangs down across the telescope). The
#     drives' coordinates come first in the state vector: θs, θr, then θ1, θ2, x1, x2.
#   - Every cylinder hangs below the slew, so its axis is not parallel to the triangle joint
#     axes, and the rotator's axis is parallel to neither: gyroscopic and out-of-plane inertia
#     terms do work on every actuator.
#   - Structure 2's telescope is a list of two stages: stage 2's cylinder frame is fixed on
#     stage 1's rod frame (the first extension), the rotator on stage 2's rod frame.
#   - Out-of-plane offsets: the boom plane is 50 mm beside the slewing axis, the second
#     telescope cylinder 15 mm beside the first, the rotator 20 mm beside the telescope; the
#     grapple's centre of mass is 40 mm off the rotator axis (so the rotator carries a gravity
#     torque whenever its axis is not vertical) and its principal axes are pitched.
#   - Structure 1's base frame Bc1 is a fixed frame on the slewing column, not the model's base.
#   - The slewing axis is vertical, so the slew torque is zero at rest: only motion loads it.
#   - The jib cylinder sits on top of the boom and pushes a lever behind the knuckle: extending
#     it folds the jib in, and it pulls (negative force) to hold the jib out against gravity.
# A real rotator hangs on a free double link below the telescope; the model class has no
# unactuated joints, so the link is rigid here (a fixed hanger).
# The numbers are invented but sized like a 10 m forwarder crane: a 2.1 m column, a 4 m boom of
# 320 kg, a 3.4 m jib of 190 kg with 2 × 1.2 m of telescope, a 260 kg grapple; cylinders
# Ø140/80 (lift), Ø125/70 (jib), Ø63/40 and Ø56/36 (telescopes); 1.58 t in all.
#
# Units: m, rad, kg, kg·m², m/s², Pa, m³, m³/s, Hz. World: x forward, y up (gravity −y),
# z lateral. Revolute joints turn about local z, prismatic joints slide along local x.
#
# Geometry (each point written in the axes where it is easiest to read):
#   column axes (frame `column`: the world axes turned by θs about the vertical, origin on the
#     slewing axis at the slewing ring): lift cylinder pivot P1 = (p1x, p1y, zc), boom joint
#     J1 = (j1x, j1y, zc);
#   boom axes (frame `boom_axes`: x along the boom from J1, at θ1 above the column's x axis):
#     lift rod eye A1 = (a1x, a1y) under the boom, knuckle J2 = (lb, 0), jib cylinder pivot
#     P2 = (p2x, p2y) on top of the boom;
#   jib axes (frame `jib_axes`: x along the jib from J2, at θ2 from the boom axis): jib rod eye
#     A2 = (a2x, a2y) on the lever behind and above J2; the telescopes slide along x;
#   rotator axes (frame `rotator`): z down across the outer telescope, the grapple below.

name: forestry-crane-slewing-telescopic-rotator
description: >
  Test model with drives and a two-stage telescope: a forwarder's loader crane with a slewing
  column, lift boom, knuckle jib, two telescopic extensions in series and a grapple rotator.

constants:
  zc: 0.05                        # the boom plane is 50 mm beside the slewing axis
  p1x: 0.42                       # lift cylinder pivot P1, column axes
  p1y: 0.50
  j1x: 0.20                       # boom joint J1, column axes (top of the column)
  j1y: 2.10
  alpha1: atan2(j1y - p1y, j1x - p1x)   # P1→J1 (≈ 97.83°)
  L1: hypot(j1x - p1x, j1y - p1y)       # ≈ 1.6151 m
  a1x: 0.80                       # lift rod eye A1, boom axes
  a1y: -0.26
  Lt1: hypot(a1x, a1y)            # ≈ 0.8412 m
  delta1: atan2(a1y, a1x)         # B11's x axis from the boom axis (≈ −18.00°)
  lb: 4.0                         # J1 → J2
  p2x: 2.0                        # jib cylinder pivot P2, boom axes
  p2y: 0.42
  beta2: atan2(-p2y, lb - p2x)    # P2→J2 in boom axes (≈ −11.86°)
  L2: hypot(lb - p2x, p2y)        # ≈ 2.0436 m
  a2x: -0.36                      # jib rod eye A2, jib axes (lever behind the knuckle)
  a2y: 0.22
  Lt2: hypot(a2x, a2y)            # ≈ 0.4219 m
  eps2: atan2(a2y, a2x)           # B12's x axis from the jib axis (≈ 148.57°)
  lg: 0.95                        # rotator axis: rotator frame → grapple jaws

gravity: [0, -9.8066, 0]

base:
  frame: pedestal                 # top of the crane pedestal on the forwarder's frame
  translation: [0, 1.4, 0]

cylinders:
  - name: lift
    bore: 0.140
    rod: 0.080
    stroke: 0.80
    dead_length: 1.30             # pin to pin at zero stroke
    rod_offset: 0.12              # pivot to piston at zero stroke
    hose_volumes: [2.5e-3, 2.5e-3]
    valve_nominal_flow: 120e-3 / 60   # 120 L/min at 35 bar
  - name: jib
    bore: 0.125
    rod: 0.070
    stroke: 0.90
    dead_length: 1.62
    rod_offset: 0.11
    hose_volumes: [3.5e-3, 3.5e-3]
    valve_nominal_flow: 100e-3 / 60
  - name: tele1
    bore: 0.063
    rod: 0.040
    stroke: 1.2
    hose_volumes: [4e-3, 4e-3]
    valve_nominal_flow: 60e-3 / 60
  - name: tele2
    bore: 0.056
    rod: 0.036
    stroke: 1.2
    hose_volumes: [4.5e-3, 4.5e-3]
    valve_nominal_flow: 50e-3 / 60

drives:
  - name: slew                    # slewing column: rack-and-pinion slewing cylinders or a motor
    coordinate: theta_s
    home: 0
    range: [-130 * deg, 130 * deg]
    mount:                        # on the pedestal, z axis turned to the world vertical
      parent: pedestal
      translation: [0, 0.25, 0]
      rotation: { x: -90 * deg }
    frame: slew_ring
  - name: rotator                 # hydraulic rotator under the telescope tip
    coordinate: theta_r
    joint_angle:                  # encoder counts the other way, zero 20° off
      offset: 20 * deg
      sign: -1
    home: 0
    range: [-170 * deg, 170 * deg]
    mount:                        # below the outer telescope's nose, z axis down across it
      parent: ext2
      translation: [2.30, -0.30, 0.02]
      rotation: { x: 90 * deg }
    frame: rotator

structures:
  - name: lift
    revolute:
      coordinate: theta1          # boom elevation in the column plane
      joint_angle:                # B11's x axis at θ1 + delta1 in column axes, Bc1 at alpha1
        offset: delta1 - alpha1   # ≈ −115.83°
        sign: 1
      home: 20 * deg              # stroke-feasible range ≈ [−10.92°, 49.58°]
      pivot_to_joint: L1
      joint_to_tip: Lt1
      cylinder: lift
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: jib
    revolute:
      coordinate: theta2          # jib angle relative to the boom (the jib hangs below it)
      joint_angle:                # B12's x axis at θ2 + eps2 in boom axes, Bc2 at beta2
        offset: eps2 - beta2      # ≈ 160.43°
        sign: 1
      home: -75 * deg
      # Declared: at zero stroke the triangle would be nearly flat (|L2 − Lt2| ≈ 1.6217 m
      # against a dead length of 1.62 m). Strokes ≈ 0.18 … 0.80 m over it.
      range: [-130 * deg, -30 * deg]
      pivot_to_joint: L2
      joint_to_tip: Lt2
      cylinder: jib
      frames: { base: Bc2, joint: B12, tip: Tc2, cylinder: B32, rod: B42 }
    prismatic:
      - coordinate: x1            # first extension out of the jib
        home: 0.6
        cylinder: tele1
        stroke_offset: 0.40       # P21 → ext1 at zero stroke
        mount: { parent: jib_axes, translation: [0.50, 0.03, 0] }
        frames: { cylinder: P21, rod: ext1 }
      - coordinate: x2            # second extension out of the first
        home: 0.6
        cylinder: tele2
        stroke_offset: 0.35       # P22 → ext2 at zero stroke
        mount: { parent: ext1, translation: [0.30, 0, 0.015] }
        frames: { cylinder: P22, rod: ext2 }

frames:
  # The slewing column: the world axes turned about the vertical, Rx(−90°)·Rz(θs)·Rx(90°).
  - name: column
    parent: slew_ring
    rotation: { x: 90 * deg }
  # Structure 1's pivot P1 on the column, x towards J1.
  - name: Bc1
    parent: column
    translation: [p1x, p1y, zc]
    rotation: { z: alpha1 }
  # Boom axes at J1 (x along the boom).
  - name: boom_axes
    parent: B11
    rotation: { z: -delta1 }
  # Structure 2's pivot P2 on top of the boom, x towards J2.
  - name: Bc2
    parent: boom_axes
    translation: [p2x, p2y, 0]
    rotation: { z: beta2 }
  # Jib axes at J2 (x along the jib).
  - name: jib_axes
    parent: B12
    rotation: { z: -eps2 }
  # Between the grapple's jaws, on the rotator axis.
  - name: jaws
    parent: rotator
    translation: [0, 0, lg]

# Inertias about the centre of mass in the body frame's axes: boxes and tubes, principal axes
# along the frame's except where noted (boom yawed 1.5°, jib rolled 4°, hanger yawed −10°,
# grapple pitched 8° about y).
bodies:
  - name: column                  # 0.5 × 2.3 × 0.5 m with the slewing housing
    frame: column
    mass: 380
    com: [0.10, 1.05, 0.02]
    inertia: [[175.43333, 0, 0], [0, 15.833333, 0], [0, 0, 175.43333]]
  - name: boom                    # 4.4 × 0.32 × 0.24 m box
    frame: boom_axes
    mass: 320
    com: [1.90, 0.04, 0]
    inertia: [[4.6185583, -13.438199, 0], [-13.438199, 517.45078, 0], [0, 0, 518.99733]]
  - name: lift_cylinder           # barrel 1.05 m, Ø170/140 mm
    frame: B31
    mass: 55
    com: [0.50, 0, 0]
    inertia: [[0.3334375, 0, 0], [0, 5.2198437, 0], [0, 0, 5.2198437]]
  - name: lift_rod                # Ø80 mm rod with piston, 1.18 m
    frame: B41
    mass: 30
    com: [0.55, 0, 0]
    inertia: [[0.024, 0, 0], [0, 3.493, 0], [0, 0, 3.493]]
  - name: jib                     # outer jib box 3.4 × 0.28 × 0.22 m, from the lever to the tip
    frame: jib_axes
    mass: 190
    com: [1.20, 0.02, 0]
    inertia: [[2.0076667, 0, 0], [0, 183.80198, -0.033053611], [0, -0.033053611, 184.27236]]
  - name: jib_cylinder            # barrel 0.95 m, Ø150/125 mm
    frame: B32
    mass: 42
    com: [0.45, 0, 0]
    inertia: [[0.20015625, 0, 0], [0, 3.2588281, 0], [0, 0, 3.2588281]]
  - name: jib_rod                 # Ø70 mm rod with piston, 1.51 m
    frame: B42
    mass: 22
    com: [0.70, 0, 0]
    inertia: [[0.013475, 0, 0], [0, 4.1869208, 0], [0, 0, 4.1869208]]
  - name: tele1_cylinder          # barrel 1.5 m inside the jib
    frame: P21
    mass: 18
    com: [0.75, 0, 0]
    inertia: [[0.02333025, 0, 0], [0, 3.3866651, 0], [0, 0, 3.3866651]]
  - name: ext1                    # first extension 2.4 × 0.22 × 0.17 m with tele1's rod
    frame: ext1
    mass: 110
    com: [1.20, 0, 0]
    inertia: [[0.70858333, 0, 0], [0, 53.064917, 0], [0, 0, 53.243667]]
  - name: tele2_cylinder          # barrel 1.45 m inside the first extension
    frame: P22
    mass: 15
    com: [0.72, 0, 0]
    inertia: [[0.019441875, 0, 0], [0, 2.6378459, 0], [0, 0, 2.6378459]]
  - name: ext2                    # second extension 2.3 × 0.17 × 0.13 m with tele2's rod
    frame: ext2
    mass: 80
    com: [1.15, -0.03, 0]
    inertia: [[0.30533333, 0, 0], [0, 35.379333, 0], [0, 0, 35.459333]]
  - name: rotator_hanger          # rigid hanger and rotator housing, 0.2 × 0.35 × 0.2 m
    frame: ext2
    mass: 45
    com: [2.30, -0.18, 0.01]
    inertia: [[0.6000462, -0.052906241, 0], [-0.052906241, 0.3093288, 0], [0, 0, 0.609375]]
  - name: grapple                 # grapple with rotator shaft, 1.2 × 0.5 × 1.1 m (jaws open)
    frame: rotator
    mass: 260
    com: [0.04, 0, 0.55]
    inertia: [[31.729856, 0, 0.68679641], [0, 57.416667, 0], [0.68679641, 0, 36.520144]]
  - name: grapple_cylinder        # the jaws' cylinder, across the grapple, off its axis
    frame: rotator
    mass: 9
    com: [-0.06, 0.12, 0.45]
    inertia: [[0.0072, 0, 0], [0, 0.1911, 0], [0, 0, 0.1911]]

end_effector: jaws

hydraulics:
  supply_pressure: 230e5
  return_pressure: 5e5
  bulk_modulus: 1000e6
  valve_nominal_pressure_drop: 35e5
  valve_bandwidth: 25
  valve_damping: 0.7

# A loading cycle: slew, turn the grapple, lift, fold, telescope. The sines are desired *velocities*
# (as model.yaml's published demo), integrated from home, θ_d = home + (A/ω)(1 − cos ωt), so the
# motion starts at rest: a position sine `home + A sin ωt` would start at θ̇_d = Aω (0.66 rad/s
# of slew, 1.97 rad/s of rotator) while the crane is at rest, a velocity step no torque-driven
# joint can follow, and the drives (torque commands from the required force recursion, no drive
# level, vdc-control.md §2.5) recover from it only through K_A (slew time constant
# M/ΣK_A of tens of seconds): 0.14 rad of slew error at 1 s, 373 mm TCP error RMS over 30 s.
# Swings from home: +0 … +63.7° (θs), +0 … +79.6° (θr), +0 … +14.9° (θ1), +0 … +19.1° (θ2),
# +0 … +0.398 m (x1), +0 … +0.375 m (x2): inside every range and stroke.
reference_motion:
  - { coordinate: theta_s, amplitude: 20 * deg, frequency: 0.1, kind: velocity }
  - { coordinate: theta_r, amplitude: 50 * deg, frequency: 0.2, kind: velocity }
  - { coordinate: theta1, amplitude: 7 * deg, frequency: 0.15, kind: velocity }
  - { coordinate: theta2, amplitude: 12 * deg, frequency: 0.2, kind: velocity }
  - { coordinate: x1, amplitude: 0.15, frequency: 0.12, kind: velocity }
  - { coordinate: x2, amplitude: 0.2, frequency: 0.17, kind: velocity }

# The controller: the defaults (vdc-control.md §4's lift and tilt values for every cylinder)
# except the telescopes' actuator gains. The default k_x = 5e-3 m makes the force loop a spring
# of β k_x = 5e6 N/m on the telescope (about 400 kg of extension, hanger and grapple on tele2):
# √(5e6/400) = 112 rad/s (18 Hz), too close to the 25 Hz valve and the 1 ms sample, and the two
# telescopes ring against each other in a ≈ 28 Hz limit cycle with their valves saturated at 75 …
# 90 % of the ticks (x1, x2 errors 55, 100 mm RMS). §4's extension gains (k_x 1e-3, k_f 8e-9,
# the published crane's telescope) give β k_x = 1e6 N/m, 50 rad/s (8 Hz). The input filter (on
# only with `--noise`): the first extension sits between the two telescopes' oil springs
# (2.33e6 and 1.40e6 N/m on ext1 and tele2's barrel, 125 kg), a mode at √(3.73e6/125) = 173 rad/s
# (27.5 Hz); §4's 24 Hz filter (2nd order, ζ = 1) lags 98° there and tele1 rings with noise
# (x1 74 mm RMS, valves saturated 6 %); at 60 Hz (49° there) x1 tracks to 1.0 mm.
controller:
  input_filter: 60                # Hz, §4's 24 Hz is the published crane's
  cylinders:
    tele1: { position_gain: 1e-3, force_gain: 8e-9 }   # §4 k_x, k_f ext
    tele2: { position_gain: 1e-3, force_gain: 8e-9 }   # §4 k_x, k_f ext
