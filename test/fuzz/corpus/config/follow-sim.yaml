# The follow mission of follow.yaml on loopback, against the simulator's
# moving target: `quadtrack-sim serve --config config/follow-sim.yaml` publishes
# the drone (drone1) and a random-walk target (target) over VRPN;
# `quadtrackd --config config/follow-sim.yaml` follows it (`quadtrackctl
# takeoff`, then `quadtrackctl mission follow`). The loopback keys are those of
# sim.yaml.

drone:
  host: 127.0.0.1          # the fake drone (quadtrack-sim serve) on this machine
  local_address: 127.0.0.1 # loopback only: nothing leaves this machine

mocap:
  tracker: drone1@127.0.0.1:3883  # quadtrack-sim serve publishes drone1 here ...
  extra_trackers: [target]        # ... and the target body (sim.target.tracker)
  local_address: 127.0.0.1        # call-back listener and UDP on loopback only

sim:
  target:                  # the target waits at its start until the drone first takes off
    area_min_m: [-2, -2]
    area_max_m: [2, 2]
