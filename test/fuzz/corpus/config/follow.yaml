# Follow a live target (mission.type follow): the reference is another tracked
# body plus an offset, known only as it comes. The controller is that of
# square-best.yaml (stiff NMPC, the velocity and input feed-forwards, which here
# carry the target's estimated velocity, TPC gains from quadtrack-tune; the
# mission preview does not apply: a live target is not known in advance).
# `quadtrack-sim run --config config/follow.yaml` flies it against the
# simulated target of sim.target (a seeded random walk at 0.2 m/s).
#
# Measured with quadtrack-sim run, 120 s, plant.input_lag_s=0.15,
# plant.actuation_delay_s=0.05, RMS / max distance to the offset target:
#   random walk  0.2 m/s  0.050 m / 0.137 m
#   ground robot 0.2 m/s  0.034 m / 0.120 m
# (the other paths, speeds and controllers: docs/follow.md).
mission:
  type: follow
  duration_s: 120
  follow:
    tracker: target
    offset_m: [0, 0, 1.5]
    max_speed_mps: 1.0     # above the target's speeds, so the reference keeps up
    max_accel_mps2: 1.0
sim:
  flight:
    initial_state: [0, 0, 1.5, 0, 0, 0]  # at the offset target's start
  target:
    enabled: true
    path: random_walk
    speed_mps: 0.2
