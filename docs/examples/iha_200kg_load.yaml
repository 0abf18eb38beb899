# The example of docs/weighing.md: model.yaml with a load it does not know, the body
# `unknown_load` (200 kg at the end effector), as the plant of a simulated weighing.
# tests/all/identify.rs checks that it is model.yaml but for these lines and that body.
# vdcgen model: the IHA heavy-duty hydraulic manipulator of Petrović & Mattila,
# "Mathematical modelling and virtual decomposition control of heavy-duty parallel–serial
# hydraulic manipulators", Mechanism and Machine Theory 170 (2022) 104680.
#
# Every value is the published one (the authors' MATLAB/Simulink initialization scripts, as
# collected in docs/iha-manipulator.md); the comment on each line names the row of
# that reference so the file can be checked against it line by line.
# Units: m, rad, kg, kg·m², m/s², Pa, m³, m³/s, Hz. Numbers may be expressions over the
# constants below (built-ins: pi, tau, e, deg = pi/180; sin cos tan asin acos atan atan2 sqrt …).
#
# Spatial conventions (seed notes): a velocity is V = [v; ω], a force F = [f; m]; revolute joints
# turn about the local z axis, prismatic joints slide along the local x axis.

name: iha-manipulator
description: >
  Three-DOF parallel–serial hydraulic manipulator at the IHA laboratory, Tampere University:
  lift and tilt links turned by cylinders in closed triangles, and a telescopic extension.
  Structure 1 = lift (revolute segment only); structure 2 = tilt (revolute + prismatic).

constants:
  L1: 1.0071227324212        # Geometry, L1: Bc1 → B11 (lift cylinder pivot to lift joint)
  L11: 0.37610632101293      # Geometry, L11: B11 → Tc1 (lift joint to lift-rod attachment)
  L2: 1.132185817991         # Geometry, L2: Bc2 → B12 (tilt cylinder pivot to tilt joint)
  L21: 0.30901132665325      # Geometry, L21: B12 → Tc2 (the seed also calls it L12)
  x10: 0.83                  # Geometry, x10: lift cylinder length at zero stroke (= lc01 + lc1)
  x20: 0.83                  # Geometry, x20: tilt cylinder length at zero stroke (= lc02 + lc2)
  lc01: 0.085                # Geometry, lc01: B31 → B41 at zero stroke
  lc02: 0.085                # Geometry, lc02: B32 → B42 at zero stroke
  lc3: 1.2                   # Geometry, lc3: B52 → P32 (extension rod frame to end object)
  alpha1: 1.9515432018109    # Geometry, α1: rotation of Bc1 in W about z
  alpha2: 0.24548563270531   # Geometry, α2: rotation Tc1 → Bc2 about z
  beta1: atan2(374.261, 935)       # Joint coordinates, β1
  beta2: atan2(45.757, 373.313)    # Joint coordinates, β2
  beta3: atan2(139.50, 1132.19)    # Joint coordinates, β3
  beta4: atan2(88.061, 296.198)    # Joint coordinates, β4

# Physical gravity in W: it points along −y. (The seed's eq. 16 writes ᵂg = [0, 9.8066, 0]
# on the forcing side of the equations; vdcgen takes the physical vector and flips it itself.)
gravity: [0, -9.8066, 0]

base:
  frame: Bc1                         # Frame chain, W → Bc1
  translation: [0.185, -0.085, 0]    # W → Bc1 translation
  rotation: { z: alpha1 }            # W → Bc1 rotation Rz(α1)

cylinders:                           # Actuators and hydraulics; forces are reported in this order
  - name: lift                       # lift (1), stroke x1
    bore: 0.080                      # piston diameter
    rod: 0.045                       # rod diameter
    stroke: 0.59                     # stroke
    dead_length: x10                 # x10 (lc01 + lc1 = 0.085 + 0.745)
    rod_offset: lc01                 # lc01: B31 → B41 at zero stroke (so B41 → Tc1 = lc1 = 0.745)
    hose_volumes: [3e-3, 3e-3]       # hose volume A / B side
    valve_nominal_flow: 100e-3 / 60  # valve nominal flow 100 L/min at 70 bar
    leakage: 1e-16                   # c_l 1e-16 m³/(s·Pa) (vdc-control.md §4, c_l)
    friction:                        # plant friction, vdc-control.md §3.4 (θ_f nominal, §4)
      coulomb: [4000, 4000]          # F_C+, F_C−, N
      stiffness: 0                   # k0, N
      viscous: [3000, 3000]          # b+, b−, N·s/m (force φ_v b ẋ)
      static: [0, 0]                 # F_S+, F_S−, N
      bristle: 5e-4                  # z_ss, m
      standstill: 3e4                # δ1, s/m
      softening: 1                   # δ, 1/N
      viscous_scale: 5               # φ_v (hard-coded in the published model)
      standstill_filter: 10          # w-filter, 1/s (hard-coded in the published model)
  - name: tilt                       # tilt (2), stroke x2
    bore: 0.080
    rod: 0.045
    stroke: 0.59
    dead_length: x20                 # x20 (lc02 + lc2)
    rod_offset: lc02                 # lc02 (so B42 → Tc2 = lc2 = 0.745)
    hose_volumes: [4e-3, 4e-3]
    valve_nominal_flow: 100e-3 / 60  # 100 L/min
    leakage: 1e-16
    friction: { coulomb: [4000, 4000], stiffness: 0, viscous: [3000, 3000], static: [0, 0], bristle: 5e-4, standstill: 3e4, softening: 1, viscous_scale: 5, standstill_filter: 10 }
  - name: extension                  # extension (3), stroke x3 (xt2 in the published model)
    bore: 0.050
    rod: 0.030
    stroke: 1.1
    hose_volumes: [5e-3, 5e-3]
    valve_nominal_flow: 40e-3 / 60   # 40 L/min
    leakage: 1e-16
    friction: { coulomb: [4000, 4000], stiffness: 0, viscous: [3000, 3000], static: [0, 0], bristle: 5e-4, standstill: 3e4, softening: 1, viscous_scale: 5, standstill_filter: 10 }

structures:
  - name: lift                       # structure 1: revolute segment only
    revolute:
      coordinate: theta1             # lift angle θ1 (encoder)
      joint_angle:                   # Joint coordinates: q1 = θ1 − π/2 − β1 − β2
        offset: -pi/2 - beta1 - beta2
        sign: 1
      home: 45 * deg                 # home θ1 = 45°
      pivot_to_joint: L1             # Bc1 → B11: [L1, 0, 0], Rz(q1)
      joint_to_tip: L11              # B11 → Tc1: [L11, 0, 0], I
      cylinder: lift                 # Bc1 → B31: Rz(q11); B31 → B41: [lc01 + x1, 0, 0]; B41 → Tc1: [lc1, 0, 0], Rz(q12)
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }

  - name: tilt                       # structure 2: revolute and prismatic segments
    revolute:
      coordinate: theta2             # tilt angle θ2 (encoder)
      joint_angle:                   # Joint coordinates: q2 = θ2 − β3 − β4
        offset: -beta3 - beta4
        sign: 1
      home: -90 * deg                # home θ2 = −90°
      pivot_to_joint: L2             # Bc2 → B12: [L2, 0, 0], Rz(q2)
      joint_to_tip: L21              # B12 → Tc2: [L21, 0, 0], I
      cylinder: tilt                 # Bc2 → B32: Rz(q21); B32 → B42: [lc02 + x2, 0, 0]; B42 → Tc2: [lc2, 0, 0], Rz(q22)
      frames: { base: Bc2, joint: B12, tip: Tc2, cylinder: B32, rod: B42 }
    prismatic:
      coordinate: x3                 # extension stroke x3
      home: 0.5                      # home x3 = 0.5 m
      cylinder: extension
      stroke_offset: 0.041           # P22 → B52: [0.041 + x3, 0, 0], I
      mount:                         # Tc2 → P22 (extension cylinder, on the tilt link)
        parent: Tc2
        translation: [-0.048858374920227, 0.36587359346146, 0.035276938723102]
        rotation:                    # R_P22 (orthonormal to about 1e-9, as published)
          - [0.95853460763586, -0.27664713597974, 0.0683942111482]
          - [0.28497614981675, 0.93051946315663, -0.23004808784757]
          - [0, 0.23999977258511, 0.9707729441837]
      frames: { cylinder: P22, rod: B52 }

frames:
  - name: Bc2                        # Tc1 → Bc2 (virtual cut of the lift link)
    parent: Tc1
    translation: [0.098495302558553, 0.01838181329939, 0]
    rotation: { z: alpha2 }          # Rz(α2)
  - name: P32                        # B52 → P32 (end object)
    parent: B52
    translation: [lc3, 0, 0]
  - name: D22                        # P32 → D22 (end effector)
    parent: P32
    translation: [0.40499744871392, -0.13130517281345, -0.013385243295654]
    rotation:                        # R_D22
      - [1, 0, 0]
      - [0, 0.9707729441837, 0.23999977258512]
      - [0, -0.23999977258512, 0.9707729441837]

# Bodies: mass; centre of mass in the body frame; inertia tensor about the centre of mass in the
# body frame, exactly as the published analytic model used them (off-diagonal terms as
# published, "per SolidWorks convention without a minus sign").
bodies:
  - name: base                       # Bc1, base (fixed)
    frame: Bc1
    mass: 307.29601379
    com: [0.14178771, 0.16555780, 0]
    inertia:
      - [5.892211080, 5.476111360, -0.000019630]
      - [5.476111360, 28.66965601, -0.000024550]
      - [-0.000019630, -0.000024550, 29.78955950]
  - name: lift_link_1                # B11, lift link, structure-1 part
    frame: B11
    mass: 25.52660174
    com: [0.23805608, 0.13201777, 0]
    inertia:
      - [0.28426000, -0.06487287, 0]
      - [-0.06487287, 0.54237481, 0]
      - [0, 0, 0.67891020]
  - name: lift_cylinder              # B31, lift cylinder
    frame: B31
    mass: 17.36281648
    com: [0.35781210, 0, 0]
    inertia: [[0.03150902, 0, 0], [0, 0.90735702, 0], [0, 0, 0.90763033]]
  - name: lift_rod                   # B41, lift rod with piston
    frame: B41
    mass: 10.34519231
    com: [0.55785997, 0, 0]
    inertia: [[0.00370720, 0, 0], [0, 0.55759812, 0], [0, 0, 0.55785997]]
  - name: lift_link_2                # Bc2, lift link, structure-2 part
    frame: Bc2
    mass: 54.58702836
    com: [0.54319901, 0.10543875, 0]
    inertia:
      - [0.48071390, 0.52924041, 0]
      - [0.52924041, 5.80912352, 0]
      - [0, 0, 5.97255351]
  - name: tilt_link                  # B12, tilt link
    frame: B12
    mass: 33.92850233
    com: [0.60504569, 0.27199376, 0.00002484]
    inertia:
      - [1.18803886, -2.36786418, 0.00280315]
      - [-2.36786418, 6.31493281, 0.00022322]
      - [0.00280315, 0.00022322, 7.40915161]
  - name: tilt_cylinder              # B32, tilt cylinder
    frame: B32
    mass: 17.36281648
    com: [0.35781210, 0, 0]
    inertia: [[0.03150902, 0, 0], [0, 0.90735702, 0], [0, 0, 0.90763033]]
  - name: tilt_rod                   # B42, tilt rod with piston
    frame: B42
    mass: 10.34519231
    com: [0.55785997, 0, 0]
    inertia: [[0.00370720, 0, 0], [0, 0.55759812, 0], [0, 0, 0.55785997]]
  - name: extension_cylinder         # P22, extension cylinder
    frame: P22
    mass: 9.26136143
    com: [0.62192523, 0, 0]
    inertia: [[0.00662754, 0, 0], [0, 1.48387017, 0], [0, 0, 1.48398069]]
  # B52: the published centre of mass and inertia look as if the rod axis were z, not x
  # (com on z, smallest moment about z). Kept as published: the authors' model used them.
  - name: extension_rod              # B52, extension rod with piston
    frame: B52
    mass: 6.73059863
    com: [0, 0, 0.56802906]
    inertia: [[0.91789884, 0, 0], [0, 0.91790043, 0], [0, 0, 0.00091463]]
  - name: end_object                 # P32, end mass object (extension boom with load)
    frame: P32
    mass: 570.18877059
    com: [0.25466704, -0.13034397, -0.01302248]
    inertia:
      - [46.81220713, 0.38607676, -0.00453819]
      - [0.38607676, 71.92201786, -1.14320993]
      - [-0.00453819, -1.14320993, 67.38128576]

  - name: unknown_load               # the load to weigh (not in model.yaml): 200 kg, 10 cm ahead
    frame: D22                       # of the end effector D22 and 5 cm below it, a point mass
    mass: 200
    com: [0.10, -0.05, 0]
    inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]

end_effector: D22                    # P32 → D22, where the end-effector wrench acts

hydraulics:                          # Actuators and hydraulics (for actuator-level and control work)
  supply_pressure: 190e5             # supply 190 bar
  return_pressure: 10e5              # return 10 bar
  bulk_modulus: 800e6                # oil bulk modulus 800 MPa
  valve_nominal_pressure_drop: 70e5  # nominal flows are given at 70 bar
  valve_bandwidth: 30                # spool dynamics 2nd order, 30 Hz
  valve_damping: 0.707               # damping 0.707

# Viscous joint damping of the plant (vdc-control.md §3.5, the Simscape model's joints), used by
# `vdcgen simulate --damping` only: N·m·s/rad at revolute joints, N·s/m at slides.
joint_damping:
  default: 0.1                       # §3.5: 0.1 N·m·s/rad at θ1, q11, q12, q21, q22 (every revolute joint)
  coordinates:
    theta2: 0.1 / deg                # §3.5: 0.1 N·m/(deg/s) at θ2 (5.73 N·m·s/rad); x3 undamped

# The published joint-mode demo (vdc-control.md §2.2, iha-manipulator.md "Reference motions"):
# the sines are desired *velocities* (10°/s, 15°/s, 0.1 m/s), integrated from home. vdcgen
# integrates exactly, θ_d = home + (A/ω)(1 − cos ωt); the published code integrates by forward
# Euler at T = 1 ms, which lags it by up to A·T/2 (0.13 mrad for θ2, 0.05 mm for x3). The motion
# drifts from home by +0 … +21.2° (θ1), +0 … +19.1° (θ2), +0 … +0.159 m (x3): inside every stroke.
reference_motion:                    # Reference motion of the published model, from home
  - { coordinate: theta1, amplitude: 10 * deg, frequency: 0.15, kind: velocity }   # θ̇1d = 10°/s · sin(2π·0.15 t)
  - { coordinate: theta2, amplitude: 15 * deg, frequency: 0.25, kind: velocity }   # θ̇2d = 15°/s · sin(2π·0.25 t)
  - { coordinate: x3, amplitude: 0.1, frequency: 0.20, kind: velocity }            # ẋ3d = 0.1 m/s · sin(2π·0.2 t)

# The published Cartesian demo (vdc-control.md §4, initializeControlModes.m): the TCP (origin
# of D22 in the world) goes home → A → B → C → D → A → home in the x–y plane, 5 s per leg,
# quintic legs with zero end velocity and acceleration, 30 s in all; z stays at home's z.
# Home's TCP is (2.7459, 0.3918, −0.0092) m.
cartesian_motion:
  axes: [x, y]                       # world axes the points give
  points:                            # m
    - [2.5, 1.0]                     # A
    - [3.0, 1.5]                     # B
    - [3.5, 1.0]                     # C
    - [3.0, 0.5]                     # D
  closed: true                       # D → A before going home
  segment_duration: 5                # s per leg

# The VDC controller: every value is the published one, each line citing its row of
# docs/vdc-control.md §4 (the defaults are the same rules with factors 1 and one set of
# cylinder gains; see the README). Factors are relative to the model's true values.
controller:
  sample_time: 1e-3                  # §4 sample time T
  joint_gain: { theta1: 3, theta2: 3, x3: 3 }  # §4 λ joint mode (θ1, θ2, x_t2)
  cartesian:
    gain: 6                          # §4 λ_X, λ_Y Cartesian (λ_Z unused: z is not controlled)
    axes: [x, y]                     # §4 Cartesian demo: a path in the world x–y plane
    damping: 0                       # the pseudo-inverse (§2.2; vdcgen's choice, §4 has no damping)
  input_filter: 24                   # §4 LPF encoders, pressures: 24 Hz, ζ = 1, Tustin
  required_acceleration: analytic    # exact (dual numbers); the published way is `{ difference: 8 }` (§4 LPF dV_r/dt 8 Hz)
  force_rate_filter: 8               # §4 LPF ḟ_p,r: 8 Hz
  adapt: true                        # §2.4 update.active = 1
  bodies:                            # all 11 bodies
    gain: 5                          # §4 K_A = 5·I₆
    rate: 10                         # §4 ρ_A = 10
    bounds: [0.7, 1.3]               # §4 θ_A bounds [0.7, 1.3]·true (ends swapped where θ < 0; zeros frozen)
    initial: 0.9                     # §4 θ̂_A(0) = 0.9·true
  cylinders:
    lift:
      position_gain: 5e-3            # §4 k_x lift
      force_gain: 2e-8               # §4 k_f lift
      hydraulic:                     # θ_d = [1/β, Aa, Ab, c_l]
        initial: 0.95                # §4 θ̂_d(0) factor lift (the areas are frozen at the true ones, §7.4)
        bounds: [[0.5, 1, 1, 0.01], [1.5, 1, 1, 100]]  # §4 θ_d bounds [0.5/β, 1.5/β], [Aa, Aa], [Ab, Ab], [c_l/100, 100 c_l]
        rate: 1e-17                  # §4 ρ_d
      valve:                         # θ_v = [cp1, cn1, cp2, cn2]
        initial: 0.97                # §4 θ̂_v(0) factor lift
        bounds: [0.7071, 1.4142]     # §4 θ_v bounds [0.7071, 1.4142]·θ̂_v(0)
        rate: 1e-17                  # §4 ρ_v
      friction:                      # θ_f = [F_C+, F_C−, k0, b+, b−, F_S+, F_S−]
        initial: 0.9                 # §4 θ_f factor lift (on the estimate only, not the plant: §7.4)
        lower: [0, 0, -2000, 0, 0, 0, 0]              # §4 θ_f bounds LB
        upper: [6000, 6000, 1000, 6000, 6000, 1000, 1000]  # §4 θ_f bounds UB
        rate: 1e5                    # §4 ρ_f
      friction_compensation: true    # §2.6 item 2
    tilt:
      position_gain: 5e-3            # §4 k_x tilt
      force_gain: 2e-8               # §4 k_f tilt
      hydraulic: { initial: 1.05, bounds: [[0.5, 1, 1, 0.01], [1.5, 1, 1, 100]], rate: 1e-17 }  # §4 θ̂_d(0) factor tilt; θ_d bounds; ρ_d
      valve: { initial: 1.05, bounds: [0.7071, 1.4142], rate: 1e-17 }  # §4 θ̂_v(0) factor tilt; bounds; ρ_v
      friction: { initial: 1.1, lower: [0, 0, -2000, 0, 0, 0, 0], upper: [6000, 6000, 1000, 6000, 6000, 1000, 1000], rate: 1e5 }  # §4 θ_f factor tilt; bounds; ρ_f
      friction_compensation: true    # §2.6 item 2
    extension:
      position_gain: 1e-3            # §4 k_x ext
      force_gain: 8e-9               # §4 k_f ext
      hydraulic: { initial: 1.1, bounds: [[0.5, 1, 1, 0.01], [1.5, 1, 1, 100]], rate: 1e-17 }  # §4 θ̂_d(0) factor ext; θ_d bounds; ρ_d
      valve: { initial: 1.0, bounds: [0.7071, 1.4142], rate: 1e-17 }  # §4 θ̂_v(0) factor ext; bounds; ρ_v
      friction: { initial: 0.9, lower: [0, 0, -2000, 0, 0, 0, 0], upper: [6000, 6000, 1000, 6000, 6000, 1000, 1000], rate: 1e5 }  # §4 θ_f factor ext; bounds; ρ_f
      friction_compensation: true    # §2.6 item 2
