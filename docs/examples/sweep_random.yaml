# A vdcgen sweep (docs/sweep.md): a Monte Carlo sample of 8 runs of the joint demo, 1 s each,
# with the noise on: payload, lift gain λ and initial uncertainty drawn per run from seed 7.
motion: joint
duration: 1
noise: true
random:
  runs: 8
  seed: 7
  vary:
    payload_kg: { uniform: [0, 250] }
    joint_gain_theta1: { uniform: [2, 6] }
    uncertainty: [published, none, 0.5]
    seed: { uniform: [1, 1000] }
