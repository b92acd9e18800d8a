# The paper's data section: meshes of 40..1600 faces, vertices/faces in
# [0.40, 0.70], watertight check at 128^3, 8192 points from the watertight
# surface; occupancy samples for encoder pretraining (inside/outside the
# watertight surface: 2048 uniform in the box, 2048 near the surface). Inputs
# and output usually come from the command line.
data:
  inputs: []
  output: prepared
  min_faces: 40
  max_faces: 1600
  min_vertex_ratio: 0.40
  max_vertex_ratio: 0.70
  sdf: {enabled: true, resolution: 128, samples: 4096, threshold: 0.05}
  points: {count: 8192, source: watertight}
  occupancy: {enabled: true, uniform: 2048, near: 2048, near_sigma: 0.01, box: 0.55, resolution: 0}  # 0: sdf.resolution
  dedup: {tolerance: 0.001}
  eval_size: 4000
  eval_max_fraction: 0.2   # eval_size is capped at this share of the kept meshes
  seed: 0
  workers: 0
