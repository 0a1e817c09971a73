# The bundled recipe trained on videos from any side (issue 31): 70% of the samples are rendered
# from a random view (the motion turned by a heading drawn from the whole circle, the camera up to
# 30 degrees above it, the frame spanning 0.9-4 times the protocol's extent); the rest keep the
# protocol's front camera. How it was trained and measured: experiments/views/README.md.
extends: bundled.yaml
data:
  view_share: 0.7
