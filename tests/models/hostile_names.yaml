# Test model: two_structures.yaml with names chosen to collide with what the emitter generates:
# coordinates `state` (the generated functions' parameter) and `t100` (the shape of a generated
# temporary), a body `out` (the name of `evaluate_into`'s output parameter) and a body
# `len_boom` (the emitter's name for the boom cylinder's length). All are valid identifiers, so
# the model loads; the emitter must still give every name in the generated code its own
# binding. The test build compiles this model's code, and tests/all/generated.rs checks it against
# the generic evaluator like every other model here (the same physics as two_structures.yaml).

name: hostile-names-knuckle-crane
description: >
  Test topology with two revolute-only structures: boom and jib of a knuckle crane without
  telescope; the jib's base frame is a virtual-cut frame fixed on the boom.

constants:
  p1x: 0.12                        # boom cylinder pivot P1 in W
  p1y: 0.45
  j1x: 0.0                         # boom joint J1 in W (top of the column)
  j1y: 1.2
  alpha1: atan2(j1y - p1y, j1x - p1x)   # direction P1→J1 in W (≈ 99.09°): rotation of Bc1
  L1: hypot(j1x - p1x, j1y - p1y)       # ≈ 0.7595 m
  a1x: 0.70                        # boom rod eye A1, boom axes (under the boom)
  a1y: -0.12
  Lt1: hypot(a1x, a1y)             # ≈ 0.7102 m
  delta1: atan2(a1y, a1x)          # B11's x axis (towards A1) from the boom axis, ≈ −9.73°
  lb: 2.2                          # boom length J1 → J2
  p2x: 1.40                        # jib cylinder pivot P2, boom axes (under the boom)
  p2y: -0.20
  beta2: atan2(-p2y, lb - p2x)     # direction P2→J2 in boom axes (≈ 14.04°)
  L2: hypot(lb - p2x, -p2y)        # ≈ 0.8246 m
  a2x: 0.35                        # jib rod eye A2, jib axes (under the jib)
  a2y: -0.15
  Lt2: hypot(a2x, a2y)             # ≈ 0.3808 m
  eps2: atan2(a2y, a2x)            # B12's x axis (towards A2) from the jib axis, ≈ −23.20°
  lj: 1.8                          # jib length J2 → tool point

gravity: [0, -9.8066, 0]

base:
  frame: Bc1                       # at P1, x towards J1
  translation: [p1x, p1y, 0]
  rotation: { z: alpha1 }

cylinders:
  - name: boom
    bore: 0.100
    rod: 0.060
    stroke: 0.55
    dead_length: 0.82              # pin to pin at zero stroke
    rod_offset: 0.09               # pivot to piston at zero stroke
    hose_volumes: [2e-3, 2e-3]
    valve_nominal_flow: 80e-3 / 60 # 80 L/min at 70 bar
  - name: jib
    bore: 0.080
    rod: 0.045
    stroke: 0.45
    dead_length: 0.66
    rod_offset: 0.08
    hose_volumes: [2.5e-3, 2.5e-3]
    valve_nominal_flow: 60e-3 / 60 # 60 L/min

structures:
  - name: boom
    revolute:
      coordinate: state           # boom elevation
      joint_angle:                 # B11's x axis is at θ1 + delta1 in W, Bc1 at alpha1
        offset: delta1 - alpha1    # ≈ −108.82°
        sign: 1
      home: 30 * deg               # range ≈ [−3.45°, 66.33°]
      pivot_to_joint: L1
      joint_to_tip: Lt1
      cylinder: boom
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: jib
    revolute:
      coordinate: t100           # jib angle relative to the boom
      joint_angle:                 # B12's x axis is at θ2 + eps2 in boom axes, Bc2 at beta2
        offset: eps2 - beta2       # ≈ −37.23°
        sign: 1
      home: -50 * deg              # range ≈ [−91.09°, −12.36°]
      pivot_to_joint: L2
      joint_to_tip: Lt2
      cylinder: jib
      frames: { base: Bc2, joint: B12, tip: Tc2, cylinder: B32, rod: B42 }

frames:
  # Virtual cut of the boom: P2 written in Tc1 (at A1, axes turned by delta1 from the boom
  # axes), i.e. Rz(−delta1)·(P2 − A1), x axis towards J2.
  - name: Bc2
    parent: Tc1
    translation:
      - (p2x - a1x) * cos(delta1) + (p2y - a1y) * sin(delta1)    # ≈ 0.70345
      - -(p2x - a1x) * sin(delta1) + (p2y - a1y) * cos(delta1)   # ≈ 0.03942
      - 0
    rotation: { z: beta2 - delta1 }                              # ≈ 23.76°
  # Tool point at the jib tip, x along the jib: Rz(−eps2)·[lj, 0, 0] in B12.
  - name: D2
    parent: B12
    translation: [lj * cos(eps2), -lj * sin(eps2), 0]
    rotation: { z: -eps2 }

# Inertias about the centre of mass in the body frame's axes (boxes rotated from the link
# axes into the segment frames, hence the xy terms).
bodies:
  - name: column                   # 0.4 × 1.2 × 0.4 m, centre (0, 0.6) in W
    frame: Bc1
    mass: 220
    com: [0.16707495, 0.094794301, 0]
    inertia:
      - [6.4524181, 3.6609464, 0]
      - [3.6609464, 28.747582, 0]
      - [0, 0, 29.333333]
  - name: boom_inner               # boom J1 … 1.2 m: 1.2 × 0.22 × 0.16 m, centre (0.6, 0.02) in boom axes
    frame: B11
    mass: 70
    com: [0.58799408, 0.12109073, 0]
    inertia:
      - [0.66341607, -1.3518715, 0]
      - [-1.3518715, 8.3175839, 0]
      - [0, 0, 8.6823333]
  - name: boom_outer               # boom 1.2 … 2.2 m (on the virtual cut): 1.0 × 0.22 × 0.16 m, centre (1.7, 0)
    frame: Bc2
    mass: 50
    com: [0.33954988, 0.12126781, 0]
    inertia:
      - [0.54156863, 0.93294118, 0]
      - [0.93294118, 4.040098, 0]
      - [0, 0, 4.3683333]
  - name: boom_cylinder            # barrel, thin tube 0.85 m, radius 0.06 m
    frame: B31
    mass: 22
    com: [0.40, 0, 0]
    inertia: [[0.0792, 0, 0], [0, 1.3641833, 0], [0, 0, 1.3641833]]
  - name: boom_rod                 # Ø60 mm rod with piston, piston to eye 0.73 m
    frame: B41
    mass: 11
    com: [0.33, 0, 0]
    inertia: [[0.00495, 0, 0], [0, 0.49096583, 0], [0, 0, 0.49096583]]
  - name: jib                      # 1.8 × 0.18 × 0.14 m, centre (0.8, 0.03) in jib axes
    frame: B12
    mass: 75
    com: [0.72349845, 0.34270979, 0]
    inertia:
      - [3.435819, -7.2585776, 0]
      - [-7.2585776, 17.261681, 0]
      - [0, 0, 20.4525]
  - name: jib_cylinder             # barrel, thin tube 0.70 m, radius 0.05 m
    frame: B32
    mass: 16
    com: [0.33, 0, 0]
    inertia: [[0.04, 0, 0], [0, 0.67333333, 0], [0, 0, 0.67333333]]
  - name: len_boom                  # Ø45 mm rod with piston, piston to eye 0.58 m
    frame: B42
    mass: 8
    com: [0.27, 0, 0]
    inertia: [[0.002025, 0, 0], [0, 0.22527917, 0], [0, 0, 0.22527917]]
  - name: out                  # 80 kg tool hanging below the tool point (in D2's axes)
    frame: D2
    mass: 80
    com: [0, -0.25, 0]
    inertia: [[2.7333333, 0, 0], [0, 2.1333333, 0], [0, 0, 2.7333333]]

end_effector: D2

hydraulics:
  supply_pressure: 200e5
  return_pressure: 5e5
  bulk_modulus: 1000e6
  valve_nominal_pressure_drop: 70e5
  valve_bandwidth: 25
  valve_damping: 0.7

reference_motion:
  - { coordinate: state, amplitude: 15 * deg, frequency: 0.15 }
  - { coordinate: t100, amplitude: 20 * deg, frequency: 0.2 }
