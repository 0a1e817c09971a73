# The first CPU model (DESIGN.md, "Training on 2 CPU cores"): D=64, 3 blocks, 4x4 patches, L=24.
# Sized so that a step stays well under a second here and a run of a few hours is thousands of steps.
extends: base.yaml
data:
  frames: 24
  image_size: 64
  views: 4
  view_size: 64
  vertex_samples: 512
model:
  dim: 64
  blocks: 3
  heads: 4
  temporal_window: 15
  video:
    patch: 16
    layers: 2
train:
  steps: 20000
  lr: 3.0e-4
  warmup_steps: 500
  val_every: 500
  checkpoint_every: 250
