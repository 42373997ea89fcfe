# The paper's square, flown to stay stable on a drone that is not the model
# (issue 19's mismatch grid: both plants, velocity gain x0.5-4, delay 0-200 ms,
# input lag 0-0.2 s), without identifying it first. What makes it robust:
# - the NMPC's model gain is 2.4x the paper's (3.5 m/s^2): the controller
#   assumes a responsive drone, so it pushes gently. A drone 4x the model's
#   gain (the attitude plant at x4 is 5.9x) with 0.5 s of delay and lags then
#   stays far from the oscillation square-best.yaml falls into there;
# - latency compensation of 0.4 s: the state is predicted that far with the
#   commands sent, which gives the loop its phase back against delay and lags;
# - the preview, the velocity and target-motion feed-forwards (the square is
#   known in advance) and the TPC's along-track integral take the lag out on
#   the edges on a drone slower than the model: it lags by the same amount on
#   every edge, so the integral is kept across the corners.
# The price is precision on a sluggish drone: see docs/controller.md's
# robustness table (tools/robustness) for every cell, and identify your drone
# (goal 2) to fly square-best.yaml instead.
model:
  velocity_gain: 3.5
control:
  estimator:
    latency_compensation_s: 0.4
  nmpc:
    horizon_alpha: 100     # the full 1 s horizon (and so the preview) from the first 50 ms
    feedforward_velocity: true
    feedforward_input: true
    feedforward_target_motion: true
    preview: true
  tpc:
    x: {kp: 1.0, ki: 0.5}
    y: {kp: 1.0, ki: 0.5}
    along_track_ki: 2.5    # the lag along the edges, kept across the corners
