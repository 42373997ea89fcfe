# The paper's Fig. 2: NMPC alone tracking the ramp of eq. (9), x_des = [0.2 t, 0, 1.5, 0]
# from x(0) = 0 (eq. 7). d converges to a constant (about 0.74 m at T_f = 1 s).
control:
  tpc:
    enabled: false
mission:
  type: ramp
  duration_s: 30
