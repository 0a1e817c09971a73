# Hypothesis: without texture-semantic injection joints lose their part identity (paper Table 2), so MPJPE rises.
model:
  injection:
    enabled: false
