# quadtrack defaults: every key, with its unit, range and default.
# Presets and site configs `extends: default.yaml` and override what differs.
# Any key can be overridden on the command line: --set control.tpc.enabled=false
# or through the environment: QUADTRACK_SET="key=value;key=value".

# --- model: the prediction model of the paper's eq. (3) ---------------------
model:
  velocity_damping: -0.5092  # 1/s, [-50, 0]; d(v_V)/dt per v_V
  velocity_gain: 1.458       # m/s^2 per unit u_f/u_s, [0.001, 100]
  climb_gain: 1.0            # m/s per unit u_z, [0.001, 100]
  yaw_rate_gain: 1.6         # rad/s per unit u_psi, [0.001, 100]

# --- control: NMPC (control.nmpc), TPC (control.tpc), loop ------------------
control:
  # (control.nmpc section)
  # (control.tpc section)

# --- mission: the reference w(t) -------------------------------------------
mission:
  # (mission section)

# --- plant: the simulated vehicle (quadtrack-sim) --------------------------
plant:
  rate_hz: 500            # Hz, [10, 100000]; RK4 integration rate
  model:                  # the plant's own coefficients; defaults are the paper's (no mismatch)
    velocity_damping: -0.5092
    velocity_gain: 1.458
    climb_gain: 1.0
    yaw_rate_gain: 1.6
  input_lag_s: 0.0        # s, [0, 10]; first-order lag on the applied inputs (0 = none)
  actuation_delay_s: 0.0  # s, [0, 2]; pure delay from command to actuation
  position_noise_m: 0.0   # m, [0, 1]; std. dev. of mocap position noise
  yaw_noise_rad: 0.0      # rad, [0, 1]; std. dev. of mocap yaw noise
  noise_seed: 1           # [0, 2^30]; seed of the noise generator

# --- drone: the AR.Drone 2.0 link -----------------------------------------
drone:
  # (drone section)

# --- mocap: motion capture over VRPN ---------------------------------------
mocap:
  # (mocap section)

# --- sim: the simulator's network endpoints (quadtrack-sim serve) ----------
sim:
  # (sim.drone section)
  # (sim.vrpn section)
