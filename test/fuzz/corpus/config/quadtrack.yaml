# quadtrackd's site config, installed as /etc/quadtrack/quadtrack.yaml (quadtrackd.service).
#
# Only what this lab sets differently goes here. Every other key keeps its default:
# config/default.yaml (installed in /usr/share/quadtrack/config/) lists each key with
# its unit, range and default, and docs/config.md explains them. A misspelt key stops
# the daemon with one line naming it (exit 78). After an edit, check it:
#   quadtrackd --config /etc/quadtrack/quadtrack.yaml --check-config
# For several drones, one file per drone (/etc/quadtrack/drone1.yaml for
# quadtrackd@drone1) that starts with `extends: quadtrack.yaml` and sets that drone's
# drone.host and mocap.tracker.

drone:
  # The drone's address. On its own access point (the laptop joined the drone's
  # Wi-Fi, ardrone2_XXXXXX) it is 192.168.1.1; in station mode (several drones on
  # the lab's network) the address the lab's router gives it.
  host: 192.168.1.1

mocap:
  # RIGID-BODY-NAME@MOCAP-PC[:PORT] (VRPN, port 3883): the rigid body's name exactly
  # as Motive or Vicon Tracker shows it, and the address of the machine streaming.
  # EDIT: the mocap PC's address. Behind a firewall or NAT that blocks the mocap PC
  # from connecting back to this laptop, the TCP-only form: drone1@tcp://10.0.0.2:3883
  tracker: drone1@10.0.0.2:3883
  frame:
    # Motive streams Y-up by default (unless "Up Axis" is set to Z); Vicon is Z-up.
    up_axis: y
    # Where the mocap origin is in the flight frame (x forward, y left, z up), in m.
    offset_m: [0, 0, 0]

geofence:
  # The box the drone must stay in (flight frame, m). Leave at least 0.5 m to the
  # walls and the nets; outside it the drone hovers, then lands.
  min_m: [-2, -2, -0.5]
  max_m: [2, 2, 2.5]

daemon:
  realtime:
    # The units allow SCHED_FIFO up to 95 and mlockall (LimitRTPRIO, LimitMEMLOCK);
    # run by hand without those limits, the daemon logs "SCHED_FIFO refused" and flies
    # with normal scheduling.
    sched_fifo_priority: 50
    mlockall: true

# The main mission (`quadtrackctl mission hover`): hover 1.5 m above the origin.
mission:
  type: hover
  hover:
    position: [0, 0, 1.5]

missions:
  # The paper's experiment: a 1.5 m square at 1.5 m, the target moving at 0.2 m/s,
  # with target position control (control.tpc, on by default).
  # `quadtrackctl mission square`
  square:
    type: square
    square:
      side_m: 1.5
      speed_mps: 0.2
      altitude_m: 1.5
      origin: [-0.75, -0.75]
