# vdcgen test model: a LINKAGE LOADER CRANE (a truck-mounted knuckle-boom crane): a lift boom
# (structure 1) in a cylinder triangle, and an outer boom (structure 2) turned through a FOUR-BAR
# LINKAGE — the outer-boom cylinder, on top of the lift boom, pushes the pin shared by a rocker
# hinged on the lift boom behind the knuckle and a coupler to the outer boom — which carries a
# telescopic extension with a load on its hook. On a fixed column.
#
# Why it exists: the four-bar segment as loader and forestry cranes use it, to turn the outer
# boom through a larger angle than a triangle can (about 125° here); and a telescope carried by
# the linkage's output link, so that the prismatic segment's mount rides on the four-bar.
#   - The outer boom's angle θ2 is measured from the lift boom's axis; extending the outer-boom
#     cylinder opens the knuckle (θ2 rises towards −25°, the boom nearly straight).
#   - The numbers are invented but sized like a 20 t·m loader crane.
#
# Units: m, rad, kg, kg·m², m/s², Pa, m³, m³/s, Hz. World: x forward, y up (gravity −y),
# z lateral. Revolute joints turn about local z.
#
# Geometry, in column axes (frame `column`, at the top of the column): lift cylinder pivot
# P1 = (p1x, p1y), boom joint J1 = (j1x, j1y). In boom axes (x along the lift boom from J1):
# lift rod eye A1 = (a1x, a1y), knuckle J2 = (lb, 0), outer-boom cylinder pivot P2 = (p2x, p2y),
# rocker hinge R = (rx, ry). The rocker (length lr) ends in the shared pin; the coupler (length lc)
# carries it to the outer boom's pin C = (cx, cy) in outer-boom axes (x from J2 along the outer
# boom). The structure's base frame Bc2 sits at P2 with x towards R; in it J2 is at (j2x, j2y).

name: linkage-loader-crane
description: >
  Test model of a linkage loader crane: a lift boom in a cylinder triangle, the outer boom turned
  through a four-bar linkage, a telescopic extension on the outer boom with a hook load.

constants:
  p1x: 0.35                       # lift cylinder pivot P1, column axes
  p1y: -1.10
  j1x: -0.10                      # boom joint J1, column axes
  j1y: 0.10
  alpha1: atan2(j1y - p1y, j1x - p1x)   # P1→J1 (≈ 110.56°)
  L1: hypot(j1x - p1x, j1y - p1y)       # ≈ 1.2816 m
  a1x: 0.95                       # lift rod eye A1, boom axes
  a1y: -0.22
  Lt1: hypot(a1x, a1y)            # ≈ 0.9751 m
  delta1: atan2(a1y, a1x)         # B11's x axis from the boom axis (≈ −13.04°)
  lb: 3.6                         # J1 → J2
  p2x: lb - 2.0                   # outer-boom cylinder pivot P2, boom axes
  p2y: 0.35
  rx: lb - 0.38                   # rocker hinge R, boom axes
  ry: 0.12
  beta2: atan2(ry - p2y, rx - p2x)      # P2→R in boom axes (≈ −7.70°)
  L2: hypot(rx - p2x, ry - p2y)         # ≈ 1.6363 m
  j2x: cos(beta2) * (lb - p2x) - sin(beta2) * p2y    # J2 in Bc2 axes
  j2y: -sin(beta2) * (lb - p2x) - cos(beta2) * p2y
  lr: 0.46                        # rocker: hinge to shared pin
  lc: 0.52                        # coupler: shared pin to outer-boom pin
  cx: -0.32                       # outer-boom pin C, outer-boom axes
  cy: 0.22
  lo: 3.0                         # J2 → the outer boom's nose

gravity: [0, -9.8066, 0]

base:
  frame: column                   # top of the crane column on the truck's frame
  translation: [0, 2.6, 0]

cylinders:
  - name: lift
    bore: 0.160
    rod: 0.090
    stroke: 0.75
    dead_length: 1.35             # pin to pin at zero stroke
    rod_offset: 0.12
    hose_volumes: [3e-3, 3e-3]
    valve_nominal_flow: 90e-3 / 60
  - name: outer
    bore: 0.125
    rod: 0.070
    stroke: 0.86
    dead_length: 1.20
    rod_offset: 0.13
    hose_volumes: [4e-3, 4e-3]
    valve_nominal_flow: 80e-3 / 60
  - name: extension
    bore: 0.080
    rod: 0.050
    stroke: 1.6
    hose_volumes: [5e-3, 5e-3]
    valve_nominal_flow: 60e-3 / 60

structures:
  - name: lift
    revolute:
      coordinate: theta1          # lift boom elevation in column axes
      joint_angle:                # B11's x axis at θ1 + delta1 in column axes, Bc1 at alpha1
        offset: delta1 - alpha1
        sign: 1
      home: 30 * deg              # stroke-feasible range ≈ [15.6°, 80.2°]
      pivot_to_joint: L1
      joint_to_tip: Lt1
      cylinder: lift
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: outer
    revolute:
      coordinate: theta2          # outer-boom angle relative to the lift boom
      joint_angle:                # the outer-boom axes at θ2 from the boom axis, Bc2 at beta2
        offset: -beta2
        sign: 1
      home: -80 * deg
      range: [-150 * deg, -25 * deg]
      pivot_to_joint: L2          # P2 → rocker hinge R
      joint_to_tip: lr            # R → the shared pin
      cylinder: outer
      frames: { base: Bc2, joint: rocker2, tip: Tc2, cylinder: B32, rod: B42 }
      four_bar:
        output_joint: [j2x, j2y]
        output_pin: [cx, cy]
        coupler_length: lc
        branch: 1                 # the shared pin above the line R → C
        frames: { coupler: link2, output: outer_axes }
    prismatic:
      coordinate: x3              # the extension out of the outer boom
      home: 0.5
      cylinder: extension
      stroke_offset: 0.9          # P23 → ext at zero stroke
      mount: { parent: outer_axes, translation: [0.6, 0.05, 0] }
      frames: { cylinder: P23, rod: ext }

frames:
  # Structure 1's pivot P1 on the column, x towards J1.
  - name: Bc1
    parent: column
    translation: [p1x, p1y, 0]
    rotation: { z: alpha1 }
  # Lift boom axes at J1.
  - name: boom_axes
    parent: B11
    rotation: { z: -delta1 }
  # Structure 2's pivot P2 on top of the lift boom, x towards R.
  - name: Bc2
    parent: boom_axes
    translation: [p2x, p2y, 0]
    rotation: { z: beta2 }
  # The outer boom's nose, where the extension leaves it.
  - name: outer_nose
    parent: outer_axes
    translation: [lo, 0, 0]
  # The hook under the extension's nose.
  - name: hook
    parent: ext
    translation: [1.9, -0.25, 0]

# Inertias about the centre of mass in the body frame's axes: boxes and tubes.
bodies:
  - name: column                  # 0.45 × 2.6 × 0.45 m with the slewing housing
    frame: column
    mass: 420
    com: [0.0, -1.2, 0]
    inertia: [[240, 0, 0], [0, 14, 0], [0, 0, 240]]
  - name: lift_boom               # 3.9 × 0.35 × 0.25 m
    frame: boom_axes
    mass: 330
    com: [1.80, 0.05, 0]
    inertia: [[5.1, 0, 0], [0, 420, 0], [0, 0, 422]]
  - name: lift_cylinder           # barrel 1.3 m, Ø190/160 mm
    frame: B31
    mass: 70
    com: [0.60, 0, 0]
    inertia: [[0.5, 0, 0], [0, 10.2, 0], [0, 0, 10.2]]
  - name: lift_rod                # Ø90 mm rod with piston, 1.3 m
    frame: B41
    mass: 40
    com: [0.62, 0, 0]
    inertia: [[0.05, 0, 0], [0, 5.6, 0], [0, 0, 5.6]]
  - name: outer_cylinder          # barrel 1.1 m, Ø150/125 mm
    frame: B32
    mass: 48
    com: [0.55, 0, 0]
    inertia: [[0.2, 0, 0], [0, 4.9, 0], [0, 0, 4.9]]
  - name: outer_rod               # Ø70 mm rod with piston, 1.2 m
    frame: B42
    mass: 24
    com: [0.60, 0, 0]
    inertia: [[0.015, 0, 0], [0, 2.9, 0], [0, 0, 2.9]]
  - name: rocker                  # two plates 0.46 × 0.12 × 0.025 m with bosses
    frame: rocker2
    mass: 26
    com: [0.23, 0, 0]
    inertia: [[0.06, 0, 0], [0, 0.50, 0], [0, 0, 0.50]]
  - name: coupler                 # the link, 0.52 m
    frame: link2
    mass: 30
    com: [0.26, 0.02, 0]
    inertia: [[0.07, 0, 0], [0, 0.70, 0], [0, 0, 0.70]]
  - name: outer_boom              # 3.1 × 0.30 × 0.22 m, the extension's barrel inside
    frame: outer_axes
    mass: 240
    com: [1.45, 0.03, 0]
    inertia: [[2.8, 0, 0], [0, 194, 0], [0, 0, 195]]
  - name: extension_cylinder      # barrel 1.7 m, Ø95/80 mm, fixed in the outer boom
    frame: P23
    mass: 35
    com: [0.85, 0, 0]
    inertia: [[0.05, 0, 0], [0, 8.5, 0], [0, 0, 8.5]]
  - name: extension               # 2.4 × 0.24 × 0.18 m with the hook's sheave
    frame: ext
    mass: 150
    com: [0.80, -0.02, 0]
    inertia: [[1.1, 0, 0], [0, 72, 0], [0, 0, 73]]
  - name: load                    # 600 kg on the hook
    frame: hook
    mass: 600
    com: [0, 0, 0]
    inertia: [[20, 0, 0], [0, 20, 0], [0, 0, 20]]

end_effector: hook

hydraulics:
  supply_pressure: 280e5          # 28 MPa
  return_pressure: 5e5
  bulk_modulus: 1200e6
  valve_nominal_pressure_drop: 35e5
  valve_bandwidth: 25
  valve_damping: 0.7

# A loading move: lift, open the knuckle, extend. The sines are desired velocities, integrated
# from home, so the motion starts at rest.
reference_motion:
  - { coordinate: theta1, amplitude: 6 * deg, frequency: 0.1, kind: velocity }
  - { coordinate: theta2, amplitude: 12 * deg, frequency: 0.1, kind: velocity }
  - { coordinate: x3, amplitude: 0.15, frequency: 0.1, kind: velocity }
