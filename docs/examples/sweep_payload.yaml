# A vdcgen sweep (docs/sweep.md): the joint demo with the published sensor noise, 2 s per run,
# over three payloads at the end effector and two noise seeds: 6 runs.
motion: joint
duration: 2
noise: true
grid:
  payload_kg: [0, 100, 200]   # in the plant only: the controller keeps model.yaml's masses
  seed: [1, 2]
