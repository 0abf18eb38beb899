# The timing of docs/sweep.md: 64 runs of 5 s of the joint demo with noise, on the compiled-in
# generated engines (no payload, so every run is the generated code's).
motion: joint
duration: 5
noise: true
grid:
  joint_gain_theta1: [2, 3, 4, 5, 6, 7, 8, 9]
  seed: [1, 2, 3, 4, 5, 6, 7, 8]
