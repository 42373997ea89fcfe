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
  rate_hz: 100             # Hz, [1, 1000]; control loop rate (one Controller::step per tick)
  estimator:               # the state [x, y, z, psi, vx_V, vy_V] from mocap poses and navdata
    velocity_source: auto  # mocap | navdata | auto (navdata while fresh, else mocap); default auto
    velocity_cutoff_hz: 10.0  # Hz, [0.1, 1000]; low-pass on differenced mocap velocity; default 10
    min_dt_s: 0.002        # s, [0, 1]; closer poses are not differenced (jitter); default 0.002
    max_dt_s: 0.2          # s, [0.001, 10], > min_dt_s; a longer gap restarts differencing; default 0.2
    pose_timeout_s: 0.25   # s, [0.001, 10]; an older pose makes the estimate stale (hover); default 0.25
    velocity_timeout_s: 0.25  # s, [0.001, 10]; older navdata velocity is not used; default 0.25
  tpc:                     # target position control, eq. (15): x_des = w + K_P e + K_I I(e)
    enabled: true          # true | false; default true (the presets ramp/square turn it off)
    integral: continuous   # continuous (I = integral of e dt, K_I in 1/s) | per_sample (I = sum of e per tick); default continuous
    x: {kp: 2.0, ki: 0.001}  # K_P [0, 100], K_I [0, 100]; the paper's x channel (default 2, 0.001)
    y: {kp: 3.0, ki: 0.001}  # the paper's y channel (default 3, 0.001)
    z: {kp: 0.0, ki: 0.0}    # default 0, 0: w passes through
    yaw: {kp: 0.0, ki: 0.0}  # default 0, 0: w passes through
    max_shift_m: 1.0       # m, [0, 100]; clamp of |x_des - w| per position channel (integrator frozen while clamped); default 1
    max_shift_rad: 0.5     # rad, [0, 3.2]; the same for yaw; default 0.5

# --- mission: the reference w(t) -------------------------------------------
mission:
  type: hover              # hover | ramp | square | waypoints | csv; default hover
  duration_s: 30           # s, [0.01, 86400]; length of a simulated flight; default 30
  hover:
    position: [0, 0, 1.5]  # m, each [-1000, 1000]; default [0, 0, 1.5]
    yaw_rad: 0             # rad, [-pi, pi]; default 0
  ramp:                    # eq. (9): w(t) = start + velocity * t
    start: [0, 0, 1.5]     # m, each [-1000, 1000]; default [0, 0, 1.5]
    velocity: [0.2, 0, 0]  # m/s, each [-10, 10]; default [0.2, 0, 0]
    yaw_rad: 0             # rad, [-pi, pi]; default 0
  square:                  # the paper's experiment (Figs. 8-10)
    side_m: 1.5            # m, [0.01, 100]; default 1.5
    speed_mps: 0.2         # m/s, [0.001, 10]; default 0.2
    altitude_m: 1.5        # m, [-1000, 100]; default 1.5
    origin: [0, 0]         # m, the first corner (x, y); default [0, 0]
    yaw_rad: 0             # rad, [-pi, pi]; default 0
    direction: ccw         # ccw | cw (first leg along +x either way); default ccw
    laps: 1                # [0, 1000]; 0 = without end; default 1
  waypoints:
    points: [[0, 0, 1.5]]  # list of [x, y, z] or [x, y, z, psi] (m, rad); default [[0, 0, 1.5]]
    speed_mps: 0.2         # m/s, [0.001, 10], along the path; default 0.2
    loop: false            # true: back to the first point, without end; default false
  csv:
    file: ""               # rows t,x,y,z,psi (s, m, rad), header optional; relative to the folder of the config file given to the program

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
  flight:                  # the in-process flight of `quadtrack-sim run`
    initial_state: [0, 0, 0, 0, 0, 0]  # x, y, z (m), psi (rad), vx_V, vy_V (m/s), each [-1000, 1000]; eq. (7); default zeros
    navdata_velocity: true # true: the plant's vehicle-frame velocity is fed as navdata each tick; default true
  # (sim.drone section)
  # (sim.vrpn section)
