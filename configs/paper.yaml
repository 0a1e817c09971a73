# The paper's run (Sec. 5.1), for GPU machines: 80k steps, batch 16, AdamW at 1e-4, learning rate
# x0.99 every 10k steps, DINOv2 ViT-S/14 features of 224x224 frames, windows of 40 frames.
# The DINOv2 weights must be converted from the official release first (see README).
extends: base.yaml
run:
  device: cuda
data:
  frames: 40
  image_size: 224
  view_size: 224
model:
  video:
    backbone: dinov2
    weights: weights/dinov2_vits14.safetensors
    patch: 14
train:
  steps: 80000
  batch_size: 16
  lr: 1.0e-4
  lr_decay: 0.99
  lr_decay_every: 10000
