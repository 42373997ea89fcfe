# The identification flight (mission.type identify, about 34 s): steps and a
# chirp on x, y, z and yaw in turn, 0.4 m / 0.25 m / 0.5 rad about the start
# point, through the position reference. The NMPC is the paper's with 10x less
# input weight, so that a step moves the drone (the paper's own barely does:
# |u_f| 0.05 for a 0.4 m step), and without feed-forwards, preview or TPC; it
# flies the whole mismatch grid (gain x0.5-4, delay 0-0.2 s, lag 0-0.2 s)
# without a hover tick and inside the geofence (docs/controller.md). Then
#   tools/quadtrack-identify FLIGHT.csv --extends square-best.yaml --out my-drone.yaml
# gives the drone's own model.* and control.estimator.latency_compensation_s
# (docs/controller.md, "Identification from a flight").
extends: default.yaml
control:
  nmpc:
    horizon_alpha: 100     # the full 1 s horizon from the first 50 ms
    q: [1, 1, 1, 0.3, 0.5, 0.5]
    r: [0.5, 0.5, 0.3, 0.31]
  tpc:
    enabled: false
mission:
  type: identify
  duration_s: 34           # the flight: 4 axes x (5 x 1 s + 3 s chirp) + 1 s at the start point
  identify:
    start: [0, 0, 1.5]
sim:
  flight:
    initial_state: [0, 0, 1.5, 0, 0, 0]  # hovering at the start point
