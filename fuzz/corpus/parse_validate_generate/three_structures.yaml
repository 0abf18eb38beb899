# vdcgen test model: THREE structures, the third ending in a prismatic segment, with
# out-of-plane rotations and translations — a slewed crane with boom (structure 1), jib
# (structure 2) and a skewed wrist carrying a telescopic stage (structure 3: revolute +
# prismatic).
#
# Why it exists: the planar models (model.yaml is nearly planar, the other test models are
# planar) cannot catch a wrong axis order, a transposed rotation or a lost z component. Here
#   - the base is slewed 25° about the world vertical and set 40 mm off the slewing axis: a
#     full 3D rotation Ry(slew)·Rz(alpha1) written entry by entry, and a translation with z;
#   - the wrist plane is rolled 15° about the jib axis ({ x: skew }) and offset 60 mm sideways,
#     so the third joint axis is not parallel to the first two and gravity loads the wrist
#     joint out of its plane;
#   - the telescope cylinder is mounted with a general rotation matrix (not about one axis)
#     and an offset with z; the end effector has its own rotation about y;
#   - several bodies have off-diagonal inertia terms in xz and yz (principal axes not aligned
#     with any frame) and centres of mass with non-zero z;
#   - the third triangle's cylinder pulls at rest (negative force), the telescope's too;
#   - structure 2's base frame hangs on B11 (not Tc1), structure 3's on a chain of two fixed
#     frames on the jib.
# The numbers are invented but physically sized (a ~1.6 m boom of 90 kg, a 1.1 m jib, a 0.9 m
# telescope stroke, a 40 kg tool).
#
# Units: m, rad, kg, kg·m², m/s², Pa, m³, m³/s, Hz. World: x forward, y up (gravity −y),
# z lateral. Revolute joints turn about local z, prismatic joints slide along local x.
#
# Geometry (each point written in the axes where it is easiest to read):
#   column axes (Ry(slew) in W, origin on the slewing axis at the ground):
#     boom cylinder pivot P1 = (p1x, p1y, zc), boom joint J1 = (j1x, j1y, zc);
#   boom axes (x along the boom from J1): boom rod eye A1, jib joint J2 = (lb, 0),
#     jib cylinder pivot P2 under the boom;
#   jib axes (frame jib_axes, x along the jib from J2): jib rod eye A2 under the jib, wrist
#     joint J3 at (lj, 0, zw);
#   wrist-plane axes (frame W3 at J3, rolled by skew about the jib axis): wrist cylinder pivot
#     P3 above the jib behind J3; wrist axes (x along the wrist link from J3, at θ3 from the
#     jib axis in the wrist plane): wrist rod eye A3 above J3.

name: three-structure-slewed-telescopic-crane
description: >
  Test topology with three structures (lift, tilt, skewed wrist with telescope), a slewed
  base, out-of-plane frames and fully populated inertia tensors.

constants:
  slew: 25 * deg                  # slewing angle of the column about the world vertical
  zc: 0.04                        # the boom plane is 40 mm off the slewing axis
  p1x: 0.15                       # boom cylinder pivot P1, column axes
  p1y: 0.40
  j1x: 0.0                        # boom joint J1, column axes
  j1y: 1.0
  alpha1: atan2(j1y - p1y, j1x - p1x)   # P1→J1 in the column plane (≈ 104.04°)
  cs: cos(slew)
  ss: sin(slew)
  ca: cos(alpha1)
  sa: sin(alpha1)
  L1: hypot(j1x - p1x, j1y - p1y)       # ≈ 0.6185 m
  a1x: 0.55                       # boom rod eye A1, boom axes
  a1y: -0.10
  Lt1: hypot(a1x, a1y)            # ≈ 0.5590 m
  delta1: atan2(a1y, a1x)         # B11's x axis from the boom axis (≈ −10.30°)
  lb: 1.6                         # J1 → J2
  p2x: 1.0                        # jib cylinder pivot P2, boom axes
  p2y: -0.18
  beta2: atan2(-p2y, lb - p2x)    # P2→J2 in boom axes (≈ 16.70°)
  L2: hypot(lb - p2x, -p2y)       # ≈ 0.6264 m
  a2x: 0.28                       # jib rod eye A2, jib axes
  a2y: -0.12
  Lt2: hypot(a2x, a2y)            # ≈ 0.3046 m
  eps2: atan2(a2y, a2x)           # B12's x axis from the jib axis (≈ −23.20°)
  lj: 1.0                         # J2 → J3 along the jib
  zw: 0.06                        # wrist bracket offset sideways from the jib plane
  skew: 15 * deg                  # roll of the wrist plane about the jib axis
  p3x: -0.45                      # wrist cylinder pivot P3, wrist-plane axes (J3 at the origin)
  p3y: 0.14
  beta3: atan2(-p3y, -p3x)        # P3→J3 (≈ −17.28°)
  L3: hypot(p3x, p3y)             # ≈ 0.4713 m
  a3x: -0.05                      # wrist rod eye A3, wrist axes
  a3y: 0.20
  Lt3: hypot(a3x, a3y)            # ≈ 0.2062 m
  eps3: atan2(a3y, a3x)           # B13's x axis from the wrist axis (≈ 104.04°)
  lc3: 1.05                       # telescope rod frame → tool point
  tool_pitch: -25 * deg           # tool tilted about the telescope's y axis

gravity: [0, -9.8066, 0]

base:
  frame: Bc1                      # at P1, x towards J1, in the slewed column plane
  translation: [cs * p1x + ss * zc, p1y, -ss * p1x + cs * zc]   # Ry(slew)·P1
  rotation:                       # Ry(slew)·Rz(alpha1), rows
    - [cs * ca, -cs * sa, ss]
    - [sa, ca, 0]
    - [-ss * ca, ss * sa, cs]

cylinders:
  - name: lift
    bore: 0.090
    rod: 0.050
    stroke: 0.42
    dead_length: 0.64
    rod_offset: 0.08
    hose_volumes: [1.5e-3, 1.5e-3]
    valve_nominal_flow: 60e-3 / 60   # 60 L/min at 70 bar
  - name: tilt
    bore: 0.070
    rod: 0.040
    stroke: 0.30
    dead_length: 0.52
    rod_offset: 0.07
    hose_volumes: [2e-3, 2e-3]
    valve_nominal_flow: 40e-3 / 60
  - name: wrist
    bore: 0.050
    rod: 0.030
    stroke: 0.22
    dead_length: 0.40
    rod_offset: 0.06
    hose_volumes: [2.5e-3, 2.5e-3]
    valve_nominal_flow: 25e-3 / 60
  - name: telescope
    bore: 0.050
    rod: 0.030
    stroke: 0.9
    hose_volumes: [3e-3, 3e-3]
    valve_nominal_flow: 40e-3 / 60

structures:
  - name: lift
    revolute:
      coordinate: theta1          # boom elevation in the column plane
      joint_angle:
        offset: delta1 - alpha1   # ≈ −114.34°
        sign: 1
      home: 30 * deg              # range ≈ [−0.04°, 62.65°]
      pivot_to_joint: L1
      joint_to_tip: Lt1
      cylinder: lift
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: tilt
    revolute:
      coordinate: theta2          # jib angle relative to the boom
      joint_angle:
        offset: eps2 - beta2      # ≈ −39.90°
        sign: 1
      home: -50 * deg             # range ≈ [−84.35°, −20.73°]
      pivot_to_joint: L2
      joint_to_tip: Lt2
      cylinder: tilt
      frames: { base: Bc2, joint: B12, tip: Tc2, cylinder: B32, rod: B42 }

  - name: wrist
    revolute:
      coordinate: theta3          # wrist angle from the jib axis, in the rolled wrist plane
      joint_angle:                # B13's x axis at θ3 + eps3 in W3, Bc3 at beta3
        offset: eps3 - beta3      # ≈ 121.32° (the other assembly branch: sin q > 0)
        sign: 1
      home: -30 * deg             # range ≈ [−69.38°, 1.25°]
      pivot_to_joint: L3
      joint_to_tip: Lt3
      cylinder: wrist
      frames: { base: Bc3, joint: B13, tip: Tc3, cylinder: B33, rod: B43 }
    prismatic:
      coordinate: x4              # telescope stroke
      home: 0.4                   # range [0, 0.9] m
      cylinder: telescope
      stroke_offset: 0.10         # P33 → B53 at zero stroke
      mount:                      # on the wrist link, beside it (z = 30 mm)
        parent: B13
        # Rz(−eps3)·[0.05, −0.08, 0.03]: the point in wrist axes, written in B13
        translation: [-0.089738181263443212, -0.029104275004359956, 0.03]
        # Rz(−eps3)·Ry(−3°)·Rx(10°): telescope axis 3° out of the wrist plane, rolled 10°
        # about itself (orthonormal to 2e-16)
        rotation:
          - [-0.24220323839144298, 0.9576080299629478, -0.15596298363130834]
          - [-0.9688129535657718, -0.23003426674473113, 0.092117843691542051]
          - [0.052335956242943835, 0.17341019887450621, 0.9834581082132785]
      frames: { cylinder: P33, rod: B53 }

frames:
  # Structure 2's pivot on the boom: Rz(−delta1)·P2 in B11, x towards J2.
  - name: Bc2
    parent: B11
    translation: [p2x * cos(delta1) + p2y * sin(delta1), -p2x * sin(delta1) + p2y * cos(delta1), 0]
    rotation: { z: beta2 - delta1 }
  # Jib axes at J2 (x along the jib).
  - name: jib_axes
    parent: B12
    rotation: { z: -eps2 }
  # Wrist plane at J3: offset sideways and rolled about the jib axis.
  - name: W3
    parent: jib_axes
    translation: [lj, 0, zw]
    rotation: { x: skew }
  # Structure 3's pivot P3 in the wrist plane, x towards J3.
  - name: Bc3
    parent: W3
    translation: [p3x, p3y, 0]
    rotation: { z: beta3 }
  # Tool point at the end of the telescope, tilted about y.
  - name: D3
    parent: B53
    translation: [lc3, -0.04, 0.02]
    rotation: { y: tool_pitch }

# Inertias about the centre of mass in the body frame's axes. Principal tensors of boxes and
# tubes were rotated into the frames; where a body's principal axes are also rolled or pitched
# (the jib casting, the wrist parts, the telescope, the tool), the xz and yz terms are non-zero.
bodies:
  - name: column                  # 0.45 × 1.0 × 0.45 m, centre on the slewing axis at 0.5 m
    frame: Bc1
    mass: 300
    com: [0.13339459, 0.12126781, -0.04]
    inertia:
      - [11.297794, 4.6911765, 0]
      - [4.6911765, 28.889706, 0]
      - [0, 0, 30.0625]
  - name: boom                    # 1.7 × 0.18 × 0.14 m, centre (0.75, 0.02) in boom axes
    frame: B11
    mass: 90
    com: [0.73432472, 0.15384148, 0]
    inertia:
      - [1.075824, -3.772032, 0]
      - [-3.772032, 21.136176, 0]
      - [0, 0, 21.918]
  - name: lift_cylinder           # tube 0.60 m, radius 0.05 m
    frame: B31
    mass: 14
    com: [0.29, 0, 0]
    inertia: [[0.035, 0, 0], [0, 0.4375, 0], [0, 0, 0.4375]]
  - name: lift_rod                # Ø50 mm rod, piston to eye 0.56 m
    frame: B41
    mass: 7
    com: [0.26, 0, 0]
    inertia: [[0.0021875, 0, 0], [0, 0.18402708, 0], [0, 0, 0.18402708]]
  - name: jib                     # 1.1 × 0.15 × 0.12 m, centre (0.5, 0.02, 0.015) in jib axes,
    frame: B12                    # principal axes rolled 20° about x, pitched 2° about y
    mass: 50
    com: [0.45169413, 0.21534255, 0.015]
    inertia:
      - [0.92753889, -1.7909825, 0.16384675]
      - [-1.7909825, 4.3378885, 0.058425995]
      - [0.16384675, 0.058425995, 5.1254059]
  - name: tilt_cylinder           # tube 0.42 m, radius 0.04 m
    frame: B32
    mass: 9
    com: [0.20, 0, 0]
    inertia: [[0.0144, 0, 0], [0, 0.1395, 0], [0, 0, 0.1395]]
  - name: tilt_rod                # Ø40 mm rod, piston to eye 0.45 m
    frame: B42
    mass: 4.5
    com: [0.21, 0, 0]
    inertia: [[0.0009, 0, 0], [0, 0.0763875, 0], [0, 0, 0.0763875]]
  - name: wrist_bracket           # part of the jib between P3 and J3, on the offset side
    frame: Bc3
    mass: 12
    com: [0.24338238, -0.008063235, 0.02]
    inertia:
      - [0.033271003, -0.020760132, 0.01306321]
      - [-0.020760132, 0.093541292, 0.0040641098]
      - [0.01306321, 0.0040641098, 0.1019877]
  - name: wrist_link              # 0.5 × 0.2 × 0.15 m, centre (0.15, 0, 0.03) in wrist axes
    frame: B13
    mass: 30
    com: [-0.036380344, -0.14552138, 0.03]
    inertia:
      - [0.65214759, -0.1239744, -0.008631711]
      - [-0.1239744, 0.1872436, 0.0021579278]
      - [-0.008631711, 0.0021579278, 0.72310881]
  - name: wrist_cylinder          # tube 0.32 m, radius 0.035 m
    frame: B33
    mass: 5
    com: [0.15, 0, 0]
    inertia: [[0.006125, 0, 0], [0, 0.045729167, 0], [0, 0, 0.045729167]]
  - name: wrist_rod               # Ø30 mm rod, piston to eye 0.34 m
    frame: B43
    mass: 2.5
    com: [0.16, 0, 0]
    inertia: [[0.00028125, 0, 0], [0, 0.024223958, 0], [0, 0, 0.024223958]]
  - name: telescope_cylinder      # tube 0.95 m, radius 0.04 m, slightly off its axis
    frame: P33
    mass: 12
    com: [0.47, -0.01, 0.01]
    inertia: [[0.0192, 0, 0], [0, 0.9121, 0], [0, 0, 0.9121]]
  - name: telescope_rod           # inner boom 1.1 × 0.1 × 0.1 m, principal axes Ry(1.5°)·Rz(1°)
    frame: B53
    mass: 28
    com: [0.50, 0, 0.01]
    inertia:
      - [0.049437576, -0.048842553, 0.073248022]
      - [-0.048842553, 2.8458138, 0.0012789872]
      - [0.073248022, 0.0012789872, 2.8447486]
  - name: tool                    # 0.3 × 0.3 × 0.25 m box, principal axes rolled 30° about x
    frame: D3
    mass: 40
    com: [0.06, 0, -0.03]
    inertia:
      - [0.50833333, 0, 0]
      - [0, 0.53125, -0.039692831]
      - [0, -0.039692831, 0.57708333]

end_effector: D3

hydraulics:
  supply_pressure: 210e5
  return_pressure: 5e5
  bulk_modulus: 1200e6
  valve_nominal_pressure_drop: 35e5
  valve_bandwidth: 30
  valve_damping: 0.75

reference_motion:
  - { coordinate: theta1, amplitude: 12 * deg, frequency: 0.15 }
  - { coordinate: theta2, amplitude: 15 * deg, frequency: 0.2 }
  - { coordinate: theta3, amplitude: 20 * deg, frequency: 0.25 }
  - { coordinate: x4, amplitude: 0.25, frequency: 0.2 }
