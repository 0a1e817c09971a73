# The recipe of the bundled model (experiments/small-zoo/model.pt, small-v23 step 2750): the
# configs/small.yaml model that also reads the driving video by classical vision, as the studies
# since the point tracks train it (experiments/point-tracks). How it was trained, with the exact
# commands: experiments/small-zoo/README.md, "How the model was made".
extends: small.yaml
data:
  clip_tracks: true  # a window's point tracks follow the whole clip from its first frame
model:
  tracks: true   # each joint's point track joins its frame tokens
  heading: true  # and the heading fitted to the tracks
diffusion:
  patch_dropout: 0.5  # half the samples read their tracks alone, the patches dropped
train:
  steps: 6000
  val_samples: 64
