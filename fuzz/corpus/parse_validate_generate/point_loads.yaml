# vdcgen test model: POINT LOADS — the one-structure luffing boom (one_structure.yaml) with a
# payload that is a point mass (inertia zero) and a cylinder rod that is a thin rod (no moment
# about its axis).
#
# Why it exists: a point mass and a thin rod have positive SEMIdefinite inertia tensors (principal
# moments 0, 0, 0 and 0, I, I), which the loader accepts (they satisfy the triangle inequality).
# Every test that runs on every test model (tests/all/physics.rs against the world's Newton–Euler,
# tests/all/generated.rs, tests/all/derivatives.rs: M stays positive definite since the boom has inertia)
# runs on this one, so a zero moment is shown to break neither the recursion nor the generated
# code, and the payload's forces are a point mass's (Newton–Euler with I = 0: m·(a − g) at the
# centre of mass, no moment).
#
# The rest is one_structure.yaml's (see it for the geometry); only the bodies differ.

name: point-loads-boom
description: >
  The one-structure boom carrying a point-mass payload (zero inertia) on an arm off the flange,
  its cylinder rod a thin rod (no moment about its axis).

constants:
  px: 0.22                        # cylinder pivot P in W, x
  py: 0.38                        # cylinder pivot P in W, y
  jx: 0.12                        # boom joint J in W, x
  jy: 0.95                        # boom joint J in W, y
  alpha: atan2(jy - py, jx - px)  # direction of P→J in W (≈ 99.95°): rotation of Bc1
  L: hypot(jx - px, jy - py)      # |PJ| ≈ 0.5787 m
  a1x: 0.42                       # rod eye on the boom, along the boom axis from J
  a1y: -0.07                      # rod eye on the boom, below the boom axis
  Lt: hypot(a1x, a1y)             # J → rod eye ≈ 0.4258 m
  delta: atan2(a1y, a1x)          # angle of the rod eye from the boom axis (≈ −9.46°)
  boom_tip: 1.60                  # J → tool flange, along the boom axis

# Physical gravity in W.
gravity: [0, -9.8066, 0]

base:
  frame: Bc1                      # at the cylinder pivot, x towards the boom joint
  translation: [px, py, 0]
  rotation: { z: alpha }

cylinders:
  - name: lift
    bore: 0.050
    rod: 0.028
    stroke: 0.36
    dead_length: 0.56             # pin to pin at zero stroke (0.36 stroke + 0.20 of ends)
    rod_offset: 0.07              # pivot to piston at zero stroke (B31 → B41)
    hose_volumes: [0.8e-3, 0.8e-3]
    valve_nominal_flow: 40e-3 / 60   # 40 L/min at 70 bar

structures:
  - name: boom
    revolute:
      coordinate: theta1          # luffing angle from the vertical; 90° = horizontal boom
      # World angle of the boom axis is pi/2 − θ; B11's x axis is delta off it, and Bc1 is
      # alpha: q = (pi/2 − θ + delta) − alpha = offset − θ.
      joint_angle:
        offset: pi/2 + delta - alpha   # ≈ −19.41°
        sign: -1
      home: 60 * deg              # boom 30° above horizontal; range ≈ [28.5°, 94.9°]
      pivot_to_joint: L
      joint_to_tip: Lt
      cylinder: lift
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

frames:
  - name: D1                      # tool flange at the boom tip, x along the boom axis
    parent: B11
    translation: [boom_tip * cos(delta), -boom_tip * sin(delta), 0]   # Rz(−delta)·[boom_tip, 0, 0]
    rotation: { z: -delta }

# Inertias about the centre of mass in the body frame's axes. The boxes' principal tensors
# were rotated into the (non-principal) segment frames, hence the off-diagonal xy terms.
bodies:
  - name: pedestal                # steel column 0.35 × 0.95 × 0.35 m, centre at (0.10, 0.40) in W
    frame: Bc1
    mass: 140
    com: [0.040435078, 0.11473885, 0]
    inertia:
      - [3.1300562, 1.5488205, 0]
      - [1.5488205, 11.68661, 0]
      - [0, 0, 11.958333]
  - name: boom                    # box beam 1.5 × 0.14 × 0.10 m, centre 0.72 along, 0.03 above the axis
    frame: B11
    mass: 55
    com: [0.70527166, 0.14795909, 0]
    inertia:
      - [0.41195495, -1.6577297, 0]
      - [-1.6577297, 10.082045, 0]
      - [0, 0, 10.402333]
  - name: lift_cylinder           # barrel as a thin tube, 0.49 m long, Ø60 mm outside
    frame: B31
    mass: 6.0
    com: [0.24, 0, 0]
    inertia: [[0.0054, 0, 0], [0, 0.12275, 0], [0, 0, 0.12275]]
  - name: lift_rod                # a thin rod along B41's x: no moment about its axis
    frame: B41
    mass: 3.0
    com: [0.23, 0, 0]
    inertia: [[0, 0, 0], [0, 0.060172, 0], [0, 0, 0.060172]]
  - name: payload                 # 25 kg point mass off the flange, out of the plane too
    frame: D1
    mass: 25
    com: [0.30, -0.12, 0.05]
    inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]

end_effector: D1

hydraulics:
  supply_pressure: 160e5
  return_pressure: 5e5
  bulk_modulus: 1200e6
  valve_nominal_pressure_drop: 70e5
  valve_bandwidth: 40
  valve_damping: 0.7

reference_motion:
  - { coordinate: theta1, amplitude: 15 * deg, frequency: 0.2 }
