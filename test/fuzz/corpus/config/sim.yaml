# The loopback configuration shared by the daemon and the simulator
# (`quadtrack-sim serve --config config/sim.yaml`): the daemon sends where the
# fake drone listens. Tests override the ports with --set drone.at_port=0 ...
# (ephemeral) and read the bound ports from serve's first line.

# --- drone: the fake AR.Drone on loopback -----------------------------------
drone:
  host: 127.0.0.1          # the fake drone (quadtrack-sim serve) on this machine
  at_port: 5556
  navdata_port: 5554
  local_address: 127.0.0.1 # loopback only: nothing leaves this machine

# --- sim.drone: the fake AR.Drone ------------------------------------------
sim:
  drone:
    takeoff_s: 2.5

# --- mocap: the simulator's VRPN server (sim.vrpn) on loopback ---------------
mocap:
  tracker: drone1@127.0.0.1:3883  # quadtrack-sim serve publishes drone1 here
  local_address: 127.0.0.1        # call-back listener and UDP on loopback only
