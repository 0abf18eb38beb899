# vdcgen benchmark model: the planar EXCAVATOR with its bucket on a FOUR-BAR LINKAGE, for the
# cost of a four-bar structure against a triangle (docs/performance.md). It is
# tests/models/excavator_full.yaml without the slew drive and the payload, its twin boom
# cylinders written as one cylinder of the same areas. Beside tests/models/excavator.yaml (the
# same boom and arm, the bucket in a triangle, the same number of bodies) it has the bucket's
# linkage and the bodies of its rocker and coupler.
#
# Units: m, rad, kg, kg·m², m/s², Pa, m³, m³/s, Hz. World: x forward, y up (gravity −y),
# z lateral. Revolute joints turn about local z. The geometry is described in
# tests/models/excavator_full.yaml.

name: excavator-13t-four-bar
description: >
  Benchmark model: the planar 13 t excavator with its bucket turned through a four-bar linkage.

constants:
  p1x: 1.00                       # boom cylinder pivot P1, carriage axes
  p1y: -0.25
  j1x: 0.45                       # boom foot J1, carriage axes
  j1y: 0.55
  alpha1: atan2(j1y - p1y, j1x - p1x)   # P1→J1 (≈ 124.51°)
  L1: hypot(j1x - p1x, j1y - p1y)       # ≈ 0.9708 m
  a1x: 2.30                       # boom rod eye A1, boom axes
  a1y: -0.20
  Lt1: hypot(a1x, a1y)            # ≈ 2.3087 m
  delta1: atan2(a1y, a1x)         # B11's x axis from the boom chord (≈ −4.97°)
  lb: 5.0                         # J1 → J2
  p2x: 2.60                       # arm cylinder pivot P2, boom axes
  p2y: 0.60
  beta2: atan2(-p2y, lb - p2x)    # P2→J2 in boom axes (≈ −14.04°)
  L2: hypot(lb - p2x, p2y)        # ≈ 2.4739 m
  a2x: -0.70                      # arm rod eye A2, arm axes
  a2y: 0.30
  Lt2: hypot(a2x, a2y)            # ≈ 0.7616 m
  eps2: atan2(a2y, a2x)           # B12's x axis from the arm axis (≈ 156.80°)
  la: 2.5                         # J2 → J3
  p3x: 0.50                       # bucket cylinder pivot P3, arm axes
  p3y: 0.35
  rx: 2.12                        # rocker hinge R, arm axes
  ry: 0.12
  beta3: atan2(ry - p3y, rx - p3x)      # P3→R in arm axes (≈ −7.70°)
  L3: hypot(rx - p3x, ry - p3y)         # ≈ 1.6363 m
  j3x: cos(beta3) * (la - p3x) - sin(beta3) * p3y    # J3 in Bc3 axes
  j3y: -sin(beta3) * (la - p3x) - cos(beta3) * p3y
  lr: 0.46                        # rocker: hinge to shared pin
  lc: 0.52                        # coupler: shared pin to bucket pin
  cx: -0.32                       # bucket pin C, bucket axes
  cy: 0.22
  lk: 1.35                        # J3 → teeth

gravity: [0, -9.8066, 0]

base:
  frame: carriage
  translation: [0, 1.05, 0]

cylinders:
  - name: boom                    # the pair 2 × Ø105/75 mm as one cylinder of the same areas
    bore: sqrt(2) * 0.105
    rod: sqrt(2) * 0.075
    stroke: 1.2
    dead_length: 1.55             # pin to pin at zero stroke
    rod_offset: 0.16              # pivot to piston at zero stroke
    hose_volumes: [4e-3, 4e-3]
    valve_nominal_flow: 200e-3 / 60   # 200 L/min at 35 bar
  - name: arm
    bore: 0.115
    rod: 0.080
    stroke: 1.2
    dead_length: 2.05
    rod_offset: 0.15
    hose_volumes: [5e-3, 5e-3]
    valve_nominal_flow: 180e-3 / 60
  - name: bucket
    bore: 0.100
    rod: 0.070
    stroke: 0.86
    dead_length: 1.20
    rod_offset: 0.13
    hose_volumes: [6e-3, 6e-3]
    valve_nominal_flow: 150e-3 / 60

structures:
  - name: boom
    revolute:
      coordinate: theta1          # boom chord elevation
      joint_angle:                # B11's x axis at θ1 + delta1 in carriage axes, Bc1 at alpha1
        offset: delta1 - alpha1   # ≈ −129.48°
        sign: 1
      home: 20 * deg
      pivot_to_joint: L1
      joint_to_tip: Lt1
      cylinder: boom
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: arm
    revolute:
      coordinate: theta2          # arm angle relative to the boom chord
      joint_angle:                # B12's x axis at θ2 + eps2 in boom axes, Bc2 at beta2
        offset: eps2 - beta2      # ≈ 170.84°
        sign: 1
      home: -100 * deg
      range: [-150 * deg, -45 * deg]
      pivot_to_joint: L2
      joint_to_tip: Lt2
      cylinder: arm
      frames: { base: Bc2, joint: B12, tip: Tc2, cylinder: B32, rod: B42 }

  - name: bucket
    revolute:
      coordinate: theta3          # bucket angle relative to the arm
      joint_angle:                # the bucket axes at θ3 from the arm axis, Bc3 at beta3
        offset: -beta3
        sign: 1
      home: -90 * deg
      range: [-150 * deg, -25 * deg]
      pivot_to_joint: L3          # P3 → rocker hinge R
      joint_to_tip: lr            # R → the shared pin
      cylinder: bucket
      frames: { base: Bc3, joint: rocker3, tip: Tc3, cylinder: B33, rod: B43 }
      four_bar:
        output_joint: [j3x, j3y]
        output_pin: [cx, cy]
        coupler_length: lc
        branch: 1                 # the shared pin above the line R → C
        frames: { coupler: hlink3, output: bucket_axes }

frames:
  # The upper carriage: the world axes turned about the vertical, Rx(−90°)·Rz(θs)·Rx(90°).
  # Structure 1's pivot P1 on the carriage, x towards J1.
  - name: Bc1
    parent: carriage
    translation: [p1x, p1y, 0]
    rotation: { z: alpha1 }
  # Boom axes at J1 (x along the chord).
  - name: boom_axes
    parent: B11
    rotation: { z: -delta1 }
  # Structure 2's pivot P2 on the boom's knee, x towards J2.
  - name: Bc2
    parent: boom_axes
    translation: [p2x, p2y, 0]
    rotation: { z: beta2 }
  # Arm axes at J2.
  - name: arm_axes
    parent: B12
    rotation: { z: -eps2 }
  # Structure 3's pivot P3 on top of the arm, x towards J3.
  - name: Bc3
    parent: arm_axes
    translation: [p3x, p3y, 0]
    rotation: { z: beta3 }
  # The teeth.
  - name: teeth
    parent: bucket_axes
    translation: [lk, 0, 0]

# Inertias about the centre of mass in the body frame's axes: boxes and tubes; the bent boom's
# principal axes are turned 4° from its chord, the arm's 3°, the bucket's −20°.
bodies:
  - name: upper_carriage          # turntable, engine, cab and counterweight, 3.4 × 1.2 × 2.5 m
    frame: carriage
    mass: 5200
    com: [-0.70, 0.45, 0.05]
    inertia: [[3332.3333, 0, 0], [0, 7717.6667, 0], [0, 0, 5633.3333]]
  - name: boom                    # bent boom, 5.4 × 0.6 × 0.5 m, centroid above the chord
    frame: boom_axes
    mass: 980
    com: [2.35, 0.28, 0]
    inertia: [[61.261418, -163.66757, 0], [-163.66757, 2390.3719, 0], [0, 0, 2410.8]]
  - name: boom_cylinders          # two barrels 1.4 m, Ø150/105 mm, at z = ±0.36 m
    frame: B31
    mass: 96
    com: [0.70, 0, 0]
    inertia: [[12.8439, 0, 0], [0, 28.32275, 0], [0, 0, 15.88115]]
  - name: boom_rods               # two Ø75 mm rods with pistons, 1.39 m, at z = ±0.36 m
    frame: B41
    mass: 64
    com: [0.65, 0, 0]
    inertia: [[8.3394, 0, 0], [0, 18.621433, 0], [0, 0, 10.327033]]
  - name: arm                     # 3.3 × 0.5 × 0.35 m, from the lever to the bucket pin
    frame: arm_axes
    mass: 520
    com: [0.85, 0.08, 0]
    inertia: [[17.404552, -24.097295, 0], [-24.097295, 475.94545, 0], [0, 0, 482.73333]]
  - name: arm_cylinder            # barrel 1.55 m, Ø160/115 mm
    frame: B32
    mass: 85
    com: [0.75, 0, 0]
    inertia: [[0.41251562, 0, 0], [0, 17.223966, 0], [0, 0, 17.223966]]
  - name: arm_rod                 # Ø80 mm rod with piston, 1.9 m
    frame: B42
    mass: 50
    com: [0.95, 0, 0]
    inertia: [[0.04, 0, 0], [0, 15.061667, 0], [0, 0, 15.061667]]
  - name: bucket_cylinder         # barrel 1.1 m, Ø140/100 mm
    frame: B33
    mass: 55
    com: [0.55, 0, 0]
    inertia: [[0.2035, 0, 0], [0, 5.6475833, 0], [0, 0, 5.6475833]]
  - name: bucket_rod               # Ø70 mm rod with piston, 1.2 m
    frame: B43
    mass: 26
    com: [0.60, 0, 0]
    inertia: [[0.016, 0, 0], [0, 3.13, 0], [0, 0, 3.13]]
  - name: side_links              # the rocker: two plates 0.46 × 0.12 × 0.03 m with bosses
    frame: rocker3
    mass: 38
    com: [0.23, 0, 0]
    inertia: [[0.09, 0, 0], [0, 0.72, 0], [0, 0, 0.72]]
  - name: h_link                  # the coupler, 0.52 m
    frame: hlink3
    mass: 45
    com: [0.26, 0.02, 0]
    inertia: [[0.11, 0, 0], [0, 1.05, 0], [0, 0, 1.05]]
  - name: bucket                  # 0.6 m³ bucket, 1.3 × 0.8 × 0.9 m, shell behind the teeth line
    frame: bucket_axes
    mass: 480
    com: [0.60, 0.22, 0]
    inertia: [[62.913067, 13.49854, 0], [13.49854, 95.086933, 0], [0, 0, 93.2]]

end_effector: teeth

hydraulics:
  supply_pressure: 343e5          # 34.3 MPa main relief
  return_pressure: 5e5
  bulk_modulus: 1200e6
  valve_nominal_pressure_drop: 35e5
  valve_bandwidth: 20
  valve_damping: 0.7

reference_motion:                 # a digging pass: boom down and up, arm in, bucket curl
  - { coordinate: theta1, amplitude: 15 * deg, frequency: 0.1 }
  - { coordinate: theta2, amplitude: 25 * deg, frequency: 0.15 }
  - { coordinate: theta3, amplitude: 30 * deg, frequency: 0.2 }
