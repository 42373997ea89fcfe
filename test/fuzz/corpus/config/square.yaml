# The paper's experiment without TPC (Figs. 8 left, 9): a square of side 1.5 m
# at 0.2 m/s and 1.5 m altitude, starting hovering at its first corner.
control:
  tpc:
    enabled: false
mission:
  type: square
  duration_s: 35           # one lap (30 s) and 5 s holding at the end
sim:
  flight:
    initial_state: [0, 0, 1.5, 0, 0, 0]
