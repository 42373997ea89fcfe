# The paper's square (a = 1.5 m at 0.2 m/s, z = 1.5 m), flown with what the
# project adds beyond the paper: mission preview over the horizon, the three
# feed-forwards, a stiffer position weight, and TPC gains from quadtrack-tune.
#
# Measured with quadtrack-sim run (whole-flight RMS d / max d, |u| <= 0.79,
# no hover ticks, no solver faults):
#   nominal plant                                  0.006 m / 0.031 m
#   plant.input_lag_s=0.15, actuation_delay_s=0.05 0.015 m / 0.055 m
#   20 % mismatch (plant.model.velocity_gain=1.1664, velocity_damping=-0.61104)
#                                                  0.009 m / 0.036 m
# (the paper's TPC run, square-tpc.yaml: 0.227 m / 0.347 m nominal).
control:
  nmpc:
    horizon_alpha: 100     # the full 1 s horizon (and so the preview) from the first 50 ms
    # Position x, y weighted 100x the paper's relative to everything else (corners are
    # cut by cm, not dm); the whole cost is then divided by 100 (the same optimum), so
    # that ||F||, which scales with the cost, stays on the paper's scale and
    # control.nmpc.convergence.residual_limit means the same (p99 0.006-0.009 here).
    q: [1, 1, 0.08, 0.03, 0.015, 0.015]
    r: [0.015, 0.015, 0.03, 0.031]
    dummy_weight: 0.0001
    feedforward_velocity: true
    feedforward_input: true
    feedforward_target_motion: true
    preview: true
  tpc:
    enabled: true
    # From `quadtrack-tune FLIGHT.csv --settle-s 8` on a no-TPC flight of the plant
    # with 0.15 s input lag and 50 ms delay, flown with this NMPC but without preview
    # and feed-forward (the TPC's shift is a target offset neither previews nor feeds
    # forward, so that flight shows the loop the shift goes through): T = 0.068 s,
    # delay 0.424 s. Kept at K_P = 0: the lagging plant leaves the stiff NMPC little
    # margin (K_P = 0.6, K_I = 1.3, the proposal for --settle-s 3, oscillates there).
    x: {kp: 0.0, ki: 0.5077}
    y: {kp: 0.0, ki: 0.5072}
