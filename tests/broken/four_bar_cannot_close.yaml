# Broken: a four-bar whose coupler is too short to reach the output pin at home.
# The linkage must close at home, away from its dead centres.
name: baseline-crane

constants:
  L: 0.6                  # pivot to joint
  Lt: 0.4                 # joint to rod tip

gravity: [0, -9.81, 0]

base:
  frame: Bc1
  translation: [0, 0.5, 0]
  rotation: { z: 0.5 }

cylinders:
  - name: lift
    bore: 0.08
    rod: 0.045
    stroke: 0.4
    dead_length: 0.5
    rod_offset: 0.08
  - name: extension
    bore: 0.05
    rod: 0.03
    stroke: 1.0

structures:
  - name: boom
    revolute:
      coordinate: theta1
      joint_angle: { offset: 0, sign: 1 }
      home: 1.6
      range: [1.0, 2.0]
      pivot_to_joint: L
      joint_to_tip: Lt
      cylinder: lift
      frames: { base: Bc1, joint: B11, tip: Tc1, cylinder: B31, rod: B41 }
      four_bar:
        output_joint: [0.9, 0.1]
        output_pin: [-0.2, 0.2]
        coupler_length: 0.01
        branch: 1
        frames: { coupler: K1, output: O1 }
    prismatic:
      coordinate: x2
      home: 0.3
      range: [0.1, 0.9]
      cylinder: extension
      mount: { parent: B11, translation: [0.1, 0.1, 0] }
      frames: { cylinder: P12, rod: B52 }

frames:
  - name: D1
    parent: B52
    translation: [1.2, 0, 0]

bodies:
  - name: base
    frame: Bc1
    mass: 100
    com: [0.1, 0.2, 0]
    inertia: [[2, 0, 0], [0, 3, 0], [0, 0, 4]]
  - name: boom
    frame: B11
    mass: 40
    com: [0.5, 0, 0]
    inertia: [[0.2, 0, 0], [0, 3, 0], [0, 0, 3]]
  - name: telescope
    frame: B52
    mass: 20
    com: [0.6, 0, 0]
    inertia: [[0.05, 0, 0], [0, 1.5, 0], [0, 0, 1.5]]

end_effector: D1

hydraulics:
  supply_pressure: 160e5
  return_pressure: 5e5
  bulk_modulus: 1200e6
  valve_nominal_pressure_drop: 70e5
  valve_bandwidth: 40
  valve_damping: 0.7

reference_motion:
  - { coordinate: theta1, amplitude: 0.3, frequency: 0.2 }
  - { coordinate: x2, amplitude: 0.2, frequency: 0.1 }
