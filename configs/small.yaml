# The first CPU model (DESIGN.md, "Training on 2 CPU cores"): D=64, 3 blocks, 8x8 patches, L=16.
# Sized so that a run of a few hours is thousands of steps. x0 prediction in the rest_offset
# representation (motion minus the rest pose): an untrained model starts near the rest pose and
# every step of learning shows in MPJPE (DESIGN.md: an eps prototype learned nothing usable in
# its first hour). The paper's eps target stays selectable: --set diffusion.prediction=eps.
extends: base.yaml
data:
  frames: 16
  image_size: 128  # the framed character's joints move 1.5-6 px per frame window at 64 px
  views: 4
  view_size: 64
  vertex_samples: 512
model:
  representation: rest_offset
  dim: 64
  blocks: 3
  heads: 4
  temporal_window: 15
  video:
    patch: 16  # 8x8 patches (4x4 at 64 px never learned to read the video)
    layers: 2
diffusion:
  prediction: x0
train:
  steps: 20000
  lr: 5.0e-4
  warmup_steps: 200
  ema_decay: 0.995  # averages ~200 steps: with 0.999 a validation at step 500 is 61% initial weights
  val_every: 250
  val_steps: 1  # as the sampler samples (below)
  checkpoint_every: 250
# The x0 network run once from pure noise (DDIM-1): its mean motion for the video, which MPJPE
# rewards. On the val cases (zoo and real characters) the sampler's MPJPE grew with the steps,
# 1 to 50 (experiments/sampler-steps); more steps sample sharper, more varied motions.
sample:
  steps: 1
eval:
  steps: 1
