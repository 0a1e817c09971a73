# Hypothesis: parent-relative offsets make 2D-to-3D lifting harder than global xyz (paper Sec. 5.3), so MPJPE rises.
model:
  representation: relative
