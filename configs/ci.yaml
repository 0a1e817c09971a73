# Tiny sizes for the test suite: every program runs end to end in seconds on 2 CPU cores.
# Nothing trained with this config is meant to be good.
extends: base.yaml
run:
  threads: 2
data:
  frames: 8
  image_size: 32
  views: 2
  view_size: 32
  vertex_samples: 64
  max_joints: 16
model:
  dim: 32
  blocks: 1
  heads: 2
  temporal_window: 7
  video:
    patch: 8
    layers: 1
  injection:
    heads: 2
diffusion:
  steps: 50
train:
  steps: 20
  batch_size: 4
  log_every: 5
  val_every: 10
  val_samples: 4
  val_steps: 5
  checkpoint_every: 10
eval:
  limit: 4
  steps: 5
  chamfer_points: 256
sample:
  steps: 5
  ik_iterations: 20
