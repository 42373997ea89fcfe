# The paper's Fig. 7: the ramp of eq. (9) with target position control at the
# paper's x-channel gains (K_P = 2, K_I = 0.001, a continuous-time integral).
control:
  tpc:
    enabled: true
