# The first CPU model (DESIGN.md, "Training on 2 CPU cores"): D=64, 3 blocks, 8x8 patches, L=16.
# Sized so that a run of a few hours is thousands of steps. x0 prediction in the offset
# representation (motion minus the rest pose): an untrained model starts near the rest pose and
# every step of learning shows in MPJPE (DESIGN.md: an eps prototype learned nothing usable in
# its first hour). The paper's eps target stays selectable: --set diffusion.prediction=eps.
extends: base.yaml
data:
  frames: 16
  image_size: 64
  views: 4
  view_size: 64
  vertex_samples: 512
model:
  representation: offset
  dim: 64
  blocks: 3
  heads: 4
  temporal_window: 15
  video:
    patch: 8  # 8x8 patches of the framed 64 px video: 4x4 (patch 16) never learned to read it
    layers: 2
diffusion:
  prediction: x0
train:
  steps: 20000
  lr: 5.0e-4
  warmup_steps: 200
  val_every: 250
  checkpoint_every: 250
