# Hypothesis: with one-way fusion (joints query the video, not back) motion cues are not filtered by the skeleton, so MPJPE rises.
model:
  fusion:
    mode: one_way
