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
  nmpc:                    # the CGMRES NMPC of OCP (4)-(8) (Ohtsuka's continuation/GMRES)
    horizon_s: 1.0         # s, [0.01, 30]; T_f of the horizon T(t) = T_f (1 - exp(-alpha t)); default 1
    horizon_alpha: 1.0     # 1/s, [0.01, 1000]; growth rate alpha of T(t) after initialisation; default 1
    steps: 20              # [1, 500]; N forward-Euler steps over the horizon (fixed at start); default 20
    gmres_iterations: 5    # [1, 100]; k_max GMRES iterations per update; default 5
    zeta: 100.0            # 1/s, [0.01, 1e6]; continuation stabilisation gain (steps are clamped to 1/zeta); default 100
    q: [1, 1, 8, 3, 1.5, 1.5]     # each [0, 1e6]; diag(Q) on [x, y, z, psi, vx_V, vy_V], eq. (8); default as shown
    r: [1.5, 1.5, 3.0, 3.1]       # each [1e-6, 1e6]; diag(R) on [u_f, u_s, u_z, u_psi], eq. (8); default as shown
    qf: [0, 0, 0, 0, 0, 0]        # each [0, 1e6]; diag of a terminal weight (the paper has none); default zeros
    dummy_weight: 0.01     # [1e-6, 10]; r_d of the dummy-input penalty -r_d v_i of the bounds |u_i| <= 1; default 0.01
    jacobian: analytic     # analytic (linearise once per update, linear sweeps) | finite_difference (Ohtsuka); default analytic
    fd_step: 1.0e-8        # [1e-12, 1e-2]; h of the forward differences (finite_difference mode); default 1e-8
    max_dt_s: 0.1          # s, [1e-4, 10]; longest continuation step (longer gaps are clamped); default 0.1
    init_tolerance: 1.0e-8 # [1e-14, 1]; ||F|| at which the Newton-GMRES cold start stops; default 1e-8
    init_max_iterations: 50     # [1, 1000]; Newton iterations of the cold start; default 50
    init_gmres_iterations: 40   # [1, 1000]; GMRES iterations per Newton step of the cold start; default 40
    divergence_threshold: 1000  # [1e-9, 1e12]; ||F|| above this is a fault: no command, caller hovers; default 1000
    convergence:           # not converged -> hover: ||F|| above residual_limit for hold_s is ControlResult kSolverNotConverged (u = 0)
      enabled: true        # true | false; default true
      residual_limit: 0.5  # ||F||, [1e-9, 1e6]; clean flights stay below 0.03 (p99); default 0.5
      hold_s: 0.1          # s, [0, 10]; this long above the limit is the fault; default 0.1
      clear_limit: 0.25    # ||F||, [0, residual_limit]; the fault clears only at or below this ...; default 0.25
      clear_s: 0.5         # s, [0, 60]; ... for this long (hysteresis); default 0.5
    feedforward_velocity: false  # true | false; beyond the paper: velocity targets = dw/dt in the vehicle frame (else 0, as the paper); default false
    feedforward_input: false     # true | false; beyond the paper: u_ref = model-inverse steady input of dw/dt (cost (u - u_ref)' R (u - u_ref), each clamped to [-1, 1]; else u_ref = 0, as the paper); default false
    feedforward_target_motion: false  # true | false; beyond the paper: the position target moves along the horizon at the reference's velocity, target(tau) = x_des + tau dw/dt (else it stands still over the horizon, as the paper); default false
    preview: false         # true | false; beyond the paper: mission preview: where the mission is known in advance (ramp, square, waypoints, csv), the target at tau along the horizon is the mission's reference at t + tau, with the feed-forwards above at that point (overrides feedforward_target_motion there; hold keeps the single target); default false
  rate_hz: 100             # Hz, [1, 1000]; control loop rate (one Controller::update per tick)
  mismatch:                # in flight: does the drone respond as model.* says? (measured horizontal gain over the model's, from the mocap poses and the commands sent)
    enabled: true          # true | false; default true
    ratio_limit: 1.5       # [1.05, 100]; warn when the measured gain is above this times the model's, or below 1/this; default 1.5
    hold_s: 3.0            # s, [0.5, 600]; ... for this long (only while the commands excite the drone enough to judge); default 3
    repeat_s: 60.0         # s, [1, 86400]; at most one warning per this long; default 60
  estimator:               # the state [x, y, z, psi, vx_V, vy_V] from mocap poses and navdata
    type: kalman           # kalman (EKF on eq. 3, the commands sent as input) | differencing (filtered differences of mocap positions); default kalman
    velocity_source: auto  # mocap | navdata | auto (navdata while fresh, else mocap); default auto
    velocity_cutoff_hz: 10.0  # Hz, [0.1, 1000]; differencing only: low-pass on differenced mocap velocity; default 10
    min_dt_s: 0.002        # s, [0, 1]; closer poses are not differenced (jitter); default 0.002
    max_dt_s: 0.2          # s, [0.001, 10], > min_dt_s; a longer gap restarts differencing; default 0.2
    pose_timeout_s: 0.25   # s, [0.001, 10]; an older pose makes the estimate stale (hover); default 0.25
    velocity_timeout_s: 0.25  # s, [0.001, 10]; older navdata velocity is not used; default 0.25
    latency_compensation_s: 0.0  # s, [0, 1] (and at most 126 ticks); predict the estimate this far ahead with the model and the commands already sent (set to the actuation delay); default 0
    kalman:                # type kalman: noise levels (standard deviations and white-noise densities)
      position_noise_m: 0.002     # m, [1e-6, 1]; mocap position noise; default 0.002
      yaw_noise_rad: 0.005        # rad, [1e-6, 1]; mocap yaw noise; default 0.005
      velocity_noise_mps: 0.05    # m/s, [1e-6, 10]; navdata velocity noise; default 0.05
      position_process_noise: 0.002  # m/s/sqrt(Hz), [0, 100]; unmodelled velocity on x, y, z; default 0.002
      yaw_process_noise: 0.05     # rad/s/sqrt(Hz), [0, 100]; unmodelled yaw rate; default 0.05
      velocity_process_noise: 0.01   # m/s^2/sqrt(Hz), [0, 100]; unmodelled force on vx_V, vy_V (raise it if eq. 3 fits the drone poorly); default 0.01
      initial_velocity_std_mps: 1.0  # m/s, [0.001, 100]; velocity uncertainty at the first pose; default 1
    jump_gate:             # a pose out of the vehicle's reach of the last accepted one is refused (a corrupted VRPN datagram that still decodes): counted, not fresh
      enabled: true        # true | false; default true
      position_m: 0.1      # m, [0.001, 100]; allowed beyond the speed bound (noise, jitter); default 0.1
      speed_mps: 5.0       # m/s, [0.1, 100]; the fastest the vehicle moves: the bound grows by this times the time since the last accepted pose (up to horizon_s); default 5
      yaw_rad: 0.3         # rad, [0.001, 3.2]; allowed yaw change beyond the yaw-rate bound; default 0.3
      yaw_rate_rad_s: 6.0  # rad/s, [0.1, 100]; the fastest it turns; default 6
      horizon_s: 0.25      # s, [0.001, 60]; the speed terms count at most this much time since the last accepted pose, so after a blackout the bound is 0.1 + 5 x 0.25 = 1.35 m, and anything farther must prove itself for relocate_s; default 0.25
      relocate_s: 2.0      # s, [0.01, 60]; refused poses consistent with each other this long are a re-location (the body re-identified elsewhere, the drone carried): the estimate restarts there, with a warning. Keep above failsafe.mocap_stale_ms + mocap_grace_ms, so in flight the failsafe lands first; default 2
  tpc:                     # target position control, eq. (15): x_des = w + K_P e + K_I I(e)
    enabled: true          # true | false; default true (the presets ramp/square turn it off)
    integral: continuous   # continuous (I = integral of e dt, K_I in 1/s) | per_sample (I = sum of e per tick); default continuous
    x: {kp: 2.0, ki: 0.001}  # K_P [0, 100], K_I [0, 100]; the paper's x channel (default 2, 0.001)
    y: {kp: 3.0, ki: 0.001}  # K_P [0, 100], K_I [0, 100]; the paper's y channel (default 3, 0.001)
    z: {kp: 0.0, ki: 0.0}    # K_P [0, 100], K_I [0, 100]; default 0, 0: w passes through
    yaw: {kp: 0.0, ki: 0.0}  # K_P [0, 100], K_I [0, 100]; default 0, 0: w passes through
    max_shift_m: 1.0       # m, [0, 100]; clamp of |x_des - w| per position channel (integrator frozen while clamped); default 1
    max_shift_rad: 0.5     # rad, [0, 3.2]; the same for yaw; default 0.5
    along_track_ki: 0.0    # 1/s (continuous) or 1/tick (per_sample), [0, 100]; beyond the paper: an integral of the error along the reference's horizontal direction of motion, kept across segments (a drone slower than the model lags the same on every edge) and applied along the present direction; clamped at max_shift_m; 0 = off (default)

# --- mission: the reference w(t) -------------------------------------------
mission:
  type: hover              # hover | ramp | square | waypoints | csv | follow | identify; default hover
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
    origin: [0, 0]         # m, each [-1000, 1000]; the first corner (x, y); default [0, 0]
    yaw_rad: 0             # rad, [-pi, pi]; default 0
    direction: ccw         # ccw | cw (first leg along +x either way); default ccw
    laps: 1                # [0, 1000]; 0 = without end; default 1
  waypoints:
    points: [[0, 0, 1.5]]  # list of [x, y, z] or [x, y, z, psi] (m, rad); default [[0, 0, 1.5]]
    speed_mps: 0.2         # m/s, [0.001, 10], along the path; default 0.2
    loop: false            # true: back to the first point, without end; default false
  csv:
    file: ""               # rows t,x,y,z,psi (s, m, rad), header optional; relative to the folder of the config file given to the program
  follow:                  # type follow: w(t) = a live target (another tracked body) + offset, known only as it comes
    tracker: target        # the target's name in mocap.extra_trackers (quadtrackd); quadtrack-sim run flies sim.target
    offset_m: [0, 0, 1.5]  # m, each [-100, 100]; where the drone stays relative to the target
    offset_frame: world    # world | target (the offset turns with the target's yaw: e.g. [-1, 0, 1] stays behind it)
    yaw: fixed             # fixed (yaw_rad) | face (toward the target, + yaw_rad) | target (the target's own yaw + yaw_rad)
    yaw_rad: 0             # rad, [-pi, pi]
    max_speed_mps: 0.5     # m/s, [0.01, 10]; the reference never moves faster (a target jump is not a drone jump)
    max_accel_mps2: 0.5    # m/s^2, [0.01, 20]; nor accelerates harder
    gain_per_s: 2.0        # 1/s, [0.01, 100]; how fast the reference closes a gap to the offset target (within the limits)
    max_yaw_rate_rad_s: 0.5  # rad/s, [0.01, 10]; the reference's yaw rate limit
    predict_s: 0.0         # s, [0, 1]; predict the target this far ahead at its estimated velocity (the known latency)
    stale_s: 0.2           # s, [0.005, 10]; no target pose this long: hold the last safe point...
    lost_grace_s: 2.0      # s, [0, 600]; ...and land if it is still stale this much longer; back before that: resume
    fence_margin_m: 0.5    # m, [0, 10], under half the fence's extent; the reference stays this far inside geofence.* (room to stop: the fence acts on position + velocity x geofence.braking_time_ms)
    filter:                # the target's constant-velocity Kalman filter (its velocity feeds control.nmpc.feedforward_*)
      position_noise_m: 0.003  # m, [1e-6, 1]; mocap position noise of the target
      yaw_noise_rad: 0.01      # rad, [1e-6, 1]
      accel_noise: 0.3         # m/s^2/sqrt(Hz), [1e-6, 1000]; how quickly the target may change velocity (higher: quicker, noisier velocity)
      yaw_accel_noise: 2.0     # rad/s^2/sqrt(Hz), [1e-6, 1000]
      reset_jump_m: 0.5        # m, [0.01, 100]; a pose this far off the prediction restarts the filter (a jump, not a motion)
      reset_gap_s: 0.5         # s, [0.01, 60]; so does a pose after a gap this long
  identify:                # type identify: the excitation flight tools/quadtrack-identify fits eq. (3) to; per axis x, y, z, yaw in turn: start, +A, start, -A, start (hold_s each), then a chirp; 5 hold_s + chirp_s per axis
    start: [0, 0, 1.5]     # m, each [-1000, 1000]; where each axis starts and the flight ends
    yaw_rad: 0             # rad, [-pi, pi]; yaw held (and stepped about on the yaw axis)
    step_m: 0.4            # m, [0.05, 2]; x and y step (and largest chirp) amplitude
    step_z_m: 0.25         # m, [0.05, 1]; z step amplitude
    step_yaw_rad: 0.5      # rad, [0.05, 1.5]; yaw step amplitude
    hold_s: 1.0            # s, [0.5, 10]; each step and each return to start is held this long
    chirp_s: 3.0           # s, [1, 30]; chirp length per axis
    chirp_hz: [0.2, 1.0]   # Hz, each [0.05, 5], end above start; the chirp sweeps up from start to end
    chirp_accel_mps2: 0.5  # m/s^2, [0.05, 2]; x, y chirp amplitude: the reference's peak acceleration stays below this (z, yaw: rate 0.3 m/s, 0.8 rad/s)
    fence_margin_m: 0.3    # m, [0, 10]; start +- the step amplitudes must lie this far inside geofence.* (else a config error)

# --- plant: the simulated vehicle (quadtrack-sim) --------------------------
plant:
  type: paper             # paper | attitude; paper: eq. (3), the controller's own model; attitude: the AR.Drone through its attitude loop (tum_ardrone's identification, docs/controller.md)
  rate_hz: 500            # Hz, [10, 100000]; RK4 integration rate
  model:                  # the paper plant's own coefficients; defaults are the paper's (no mismatch)
    velocity_damping: -0.5092  # 1/s, [-50, 0]; as model.*
    velocity_gain: 1.458       # m/s^2 per unit u_f/u_s, [0.001, 100]
    climb_gain: 1.0            # m/s per unit u_z, [0.001, 100]
    yaw_rate_gain: 1.6         # rad/s per unit u_psi, [0.001, 100]
  attitude:               # the attitude plant (Engel, Sturm, Cremers 2012); a PCMD is scaled by drone.limits.* (run) or the CONFIG the session sent (serve)
    c1: 0.58              # 1/s, [0.01, 100]; dv/dt = c1 (c2 F - v): horizontal velocity response
    c2: 17.8              # m/s, [0.01, 1000]; velocity per unit horizontal thrust component F = sin(tilt)
    c3: 10.0              # 1/s, [0.1, 1000]; the tilt follows PCMD x euler_angle_max at this rate
    c5: 10.0              # 1/s, [0.1, 1000]; the yaw rate follows PCMD x control_yaw at this rate
    c7: 1.4               # 1/s, [0.1, 1000]; the climb rate follows PCMD x control_vz_max at this rate
    mocap_latency_s: 0.01     # s, [0, 1]; quadtrack-sim run: the mocap pose is this old (serve: sim.faults.mocap.latency_ms)
    velocity_noise_m_s: 0.02  # m/s, [0, 1]; std. dev. of navdata's vx, vy, vz
    angle_noise_rad: 0.002    # rad, [0, 0.5]; std. dev. of navdata's tilt and yaw
  velocity_gain_scale: 1.0  # [0.01, 100]; mismatch: horizontal acceleration per PCMD x this (both plants)
  input_lag_s: 0.0        # s, [0, 10]; first-order lag on the applied inputs (0 = none)
  actuation_delay_s: 0.0  # s, [0, 2]; pure delay from command to actuation (0.1 when type is attitude: tum_ardrone's command-to-effect delay)
  position_noise_m: 0.0   # m, [0, 1]; std. dev. of mocap position noise
  yaw_noise_rad: 0.0      # rad, [0, 1]; std. dev. of mocap yaw noise
  noise_seed: 1           # [0, 2^30]; seed of the noise generator

# --- drone: the AR.Drone 2.0 link -----------------------------------------
drone:
  host: 192.168.1.1        # IPv4 address of the drone (its access point); never a host name
  at_port: 5556            # [1, 65535]; the drone's AT command port
  navdata_port: 5554       # [1, 65535]; the drone's navdata port
  local_address: 0.0.0.0   # local sockets bind here, on ephemeral ports
  period_ms: 30            # ms, [5, 200]; REF + PCMD send period (the drone wants ~30 ms)
  min_at_interval_ms: 5    # ms, [0, period_ms]; AT send-rate ceiling: a control tick sooner than this after the last AT datagram leaves its command to the next send (no burst after a stall); 0: no ceiling
  trigger_interval_ms: 200   # ms, [10, 5000]; navdata trigger repeat while none arrives
  connect_timeout_ms: 5000   # ms, [100, 600000]; then report "no navdata" (and keep trying)
  link_degraded_ms: 300      # ms, [50, 10000]; navdata silent this long: hover, re-trigger
  link_lost_ms: 2000         # ms, [link_degraded_ms, 60000]; then re-establish the session
  command_timeout_ms: 250    # ms, [10, 10000]; an older setpoint decays to hover (PCMD flag 0)
  config_ack_timeout_ms: 1000  # ms, [50, 10000]; per CONFIG: ACK set, then ACK cleared
  config_retries: 2          # [0, 10]; resends of an unacknowledged CONFIG
  takeoff_start_timeout_ms: 1500  # ms, [100, 30000]; REF takeoff -> TAKING OFF
  takeoff_timeout_ms: 8000   # ms, [takeoff_start_timeout_ms, 60000]; -> HOVERING
  land_timeout_ms: 8000      # ms, [100, 60000]; REF land -> LANDED
  emergency_timeout_ms: 1000  # ms, [50, 10000]; REF bit 8 held -> state bit 31 changes
  min_takeoff_battery_pct: 30  # %, [0, 100]; take-off refused below this navdata battery level
  navdata_demo: true         # true: demo navdata (~15 Hz); false: full navdata (~200 Hz)
  session_id: 5174a001       # 8 hex digits; multi-config ids sent as CONFIG_IDS before each CONFIG
  profile_id: 5174a002       # 8 hex digits
  application_id: 5174a003   # 8 hex digits
  limits:                    # written at connect, one CONFIG at a time (not again on a reconnect in the air; outdoor/hull never in flight)
    euler_angle_max: 0.2094  # rad, [0, 0.52]; tilt at full PCMD roll/pitch (control:euler_angle_max)
    control_vz_max: 0.7      # m/s, [0.2, 2.0]; climb rate at full PCMD gaz (sent in mm/s)
    control_yaw: 1.745       # rad/s, [0.7, 6.11]; yaw rate at full PCMD yaw
    altitude_max: 3.0        # m, [0.5, 100]; the drone's ceiling (sent in mm)
    outdoor: false           # control:outdoor (selects the drone's outdoor limit set)
    flight_without_shell: false  # control:flight_without_shell (outdoor hull fitted)

# --- mocap: motion capture over VRPN ---------------------------------------
mocap:
  tracker: drone1@127.0.0.1:3883  # VRPN name: rigid body @ server. name@host[:port] = call-back mode
                                  # (reports over UDP; this host must accept inbound TCP), or
                                  # name@tcp://host:port = TCP only (behind NAT or a firewall)
  sensor: 0                # [0, 65535]; the rigid body's sensor number (Motive, Vicon: 0)
  extra_trackers: []       # more bodies from the same server: [{name: target, sensor: 0}, ...]
  frame:                   # the mocap frame -> world frame (x forward, y left, z up)
    up_axis: z             # z | y; the mocap system's up axis (Motive's default is y, Vicon's z)
    rotation_rpy_deg: [0, 0, 0]  # deg, each [-360, 360]; fixed rotation mocap -> world, Rz*Ry*Rx
    offset_m: [0, 0, 0]    # m, each [-1000, 1000]; world position of the mocap origin
  local_address: ""        # IPv4 to listen on and announce (call-back); "" = the one routing to the server
  local_tcp_port: 0        # [0, 65535]; call-back listen port (0 = ephemeral; fix it for a firewall rule)
  local_udp_port: 0        # [0, 65535]; UDP report port (0 = ephemeral)
  request_interval_ms: 1000    # ms, [10, 10000]; call-back requests repeat this often until called back
  reconnect_initial_ms: 100    # ms, [1, 60000]; back-off after a lost link, doubling each time...
  reconnect_max_ms: 2000       # ms, [reconnect_initial_ms, 60000]; ...up to this
  handshake_timeout_ms: 2000   # ms, [10, 60000]; TCP connect and cookie exchange
  link_timeout_ms: 3000        # ms, [0, 60000]; nothing received this long: reconnect (0 = never)
  ping_interval_ms: 1000       # ms, [0, 60000]; liveness ping to the server (0 = none)
  stale_ms: 100                # ms, [1, 10000]; a pose older than this is stale

# --- daemon: quadtrackd -----------------------------------------------------
daemon:
  socket: /run/quadtrack/ctl.sock  # path of the control Unix socket (mode 0660; <= 99 bytes); beside it PATH.urgent, a datagram socket for land and emergency only; quadtrackctl --socket / $QUADTRACK_SOCKET
  control:
    max_clients: 8         # [1, 1024]; connections served at once; at the limit a newcomer evicts the oldest client that sent nothing and was never served, else it is answered "too many clients" and closed
    idle_timeout_s: 10     # s, [0.01, 3600]; a request not complete this long after connect or the last reply: disconnected
    request_timeout_s: 1   # s, [0.01, 3600]; a request begun (its first byte read) not complete this long after: disconnected
  autostart: false         # true | false; take off once mocap and navdata are healthy, fly `mission`, land
  exit_when_landed: false  # true | false; exit 0 once landed after a flight
  shutdown_timeout_ms: 20000  # ms, [100, 600000]; SIGTERM in flight: wait this long for landed, then exit 75
  warn_mocap_attempts: 5   # [1, 100000]; warn when the mocap server is still unreachable after this many attempts (call-back requests, connects) since the last link; again every 10 s
  deadline_factor: 1.5     # [1.05, 10]; no pose for this many control periods (1/control.rate_hz): tick anyway; a tick later than deadline_factor + 0.5 periods is a deadline miss
  realtime:                # the flight thread; what was granted is logged and shown in status
    sched_fifo_priority: 0 # [0, 99]; 0 = normal scheduling, else SCHED_FIFO at this priority (needs CAP_SYS_NICE or LimitRTPRIO)
    mlockall: false        # true | false; lock all pages in memory (needs LimitMEMLOCK)
    cpu: -1                # [-1, 1023]; pin the flight thread to this CPU (-1 = any)

# --- supervisor: take-off and missions ---------------------------------------
supervisor:
  battery_takeoff_pct: 30  # %, [0, 100], >= failsafe.battery_land_pct; no take-off below
  takeoff_timeout_ms: 10000  # ms, [100, 120000]; not flying by then: land (clears the take-off bit)
  land_retry_ms: 5000      # ms, [100, 120000]; the land request repeats this often while airborne
  mission_start_radius_m: 0.15  # m, [0.01, 100]; a mission starts once within this of its start point (held there until then)
  mission_start_speed_m_s: 0.1  # m/s, [0.01, 10]; ... and slower than this (navdata's vx, vy, vz): a drone still climbing there would overshoot it
  mission_start_timeout_ms: 30000  # ms, [1000, 600000]; not at the start point this long after setting out for it (a wind the position loop cannot cancel): within mission_start_wide_radius_m the mission starts from there (mission_started_wide), farther off it is abandoned (mission_start_timeout): an operator's flight holds at the start point, an autostart flight lands
  mission_start_wide_radius_m: 0.5  # m, [0.01, 100], >= mission_start_radius_m; how far off a mission may still start after mission_start_timeout_ms
  resume_mission: false    # true | false; a fault that clears within its grace period resumes the mission it interrupted (its clock ran on); false: hold there (an autostart flight lands)
  frame_check:             # cross-checks of the mocap frame against the drone's own sensors (docs/flying.md)
    ground: true           # true | false; refuse take-off while the mocap pose disagrees with the drone on the floor
    floor_max_m: 0.2       # m, [0.01, 10]; |mocap z| with the drone on the floor at most this
    tilt_max_deg: 5        # deg, [0.5, 45]; mocap roll / pitch vs navdata's
    up_axis_tilt_deg: 60   # deg, [10, 90]; a mocap tilt beyond this is named an up-axis mix-up
    still_speed_m_s: 0.1   # m/s, [0.01, 5]; one source says moving above this while the other says still (below half of it)
    probe: true            # true | false; after our take-off: climb check, then a small forward and sideways probe before the controller flies
    climb_tolerance_m: 0.2 # m, [0.01, 5]; mocap climb vs navdata's altitude change during the take-off
    probe_command: 0.15    # [0.02, 0.5]; normalised PCMD pitch / roll of each probe leg (open loop, body frame)
    settle_ms: 300         # ms, [0, 5000]; hover before the first leg
    leg_ms: 800            # ms, [100, 3000]; each leg's command
    brake_ms: 800          # ms, [100, 5000]; hover after each leg
    min_move_m: 0.02       # m, [0.001, 1]; navdata's displacement of a leg at least this, else inconclusive (lands)
    angle_max_deg: 30      # deg, [5, 80]; mocap vs navdata direction of each leg
    scale_max: 2.0         # [1.1, 10]; mocap / navdata displacement of a leg within [1/x, x]
    monitor: true          # true | false; in flight: navdata body velocity and tilt vs the mocap's velocity (in the body frame) and tilt
    window_ms: 300         # ms, [50, 5000]; the innovation is averaged over this
    velocity_max_m_s: 0.15 # m/s, [0.02, 5]; mean innovation above this...
    sustain_ms: 300        # ms, [0, 10000]; ...this long: failsafe frame_mismatch (hover, then land)
    monitor_tilt_max_deg: 5 # deg, [1, 45]; in flight: mean navdata vs mocap tilt above this, as long: frame_mismatch

# --- failsafe: what the supervisor does when an input fails -----------------
failsafe:
  mocap_stale_ms: 150      # ms, [1, 10000]; an older pose is stale: hover (PCMD flag 0)...
  mocap_grace_ms: 1000     # ms, [0, 60000]; ...and land if it stays stale this long
  navdata_stale_ms: 500    # ms, [1, 60000]; older navdata is lost: hover...
  navdata_grace_ms: 2000   # ms, [0, 60000]; ...and land if it persists
  geofence_grace_ms: 1000  # ms, [0, 60000]; outside the geofence: hover, then land after this
  controller_grace_ms: 2000  # ms, [0, 60000]; solver or estimate fault: hover, then land after this
  frame_mismatch_grace_ms: 1000  # ms, [0, 60000]; mocap and navdata disagree in flight: hover, then land after this (never recovers)
  battery_land_pct: 25     # %, [0, 100]; below this in flight: land at once

# --- geofence: the box the drone must stay in (world frame) -----------------
geofence:
  enabled: true            # true | false
  min_m: [-3, -3, -0.5]    # m, each [-1000, 1000]; x, y, z lower corner
  max_m: [3, 3, 3]         # m, each [-1000, 1000], above min_m; upper corner
  braking_time_ms: 500     # ms, [0, 10000]; the fence acts on position + mocap velocity x this (where a hover stops it)

# --- missions: more named missions for `quadtrackctl mission NAME` -------------
# `mission` (above) is the default, named after its type; each entry here has
# the keys of `mission`, e.g.  missions: {small: {type: square, square: {side_m: 0.5}}}
missions: {}

# --- sim: the simulator's network endpoints (quadtrack-sim serve) ----------
sim:
  flight:                  # the in-process flight of `quadtrack-sim run`
    initial_state: [0, 0, 0, 0, 0, 0]  # x, y, z (m), psi (rad), vx_V, vy_V (m/s), each [-1000, 1000]; eq. (7); default zeros
    navdata_velocity: true # true: the plant's vehicle-frame velocity is fed as navdata each tick; default true
  drone:                   # the fake AR.Drone (listens on drone.host / drone.at_port / drone.navdata_port)
    update_rate_hz: 200      # Hz, [10, 2000]; vehicle and link update rate
    watchdog_ms: 50          # ms, [1, 10000]; no command this long: state bit 30 until AT*COMWDG
    command_hold_ms: 250     # ms, [1, 10000]; a PCMD is held this long, then the drone hovers
    drop_after_ms: 2000      # ms, [10, 60000]; no command this long: client dropped, navdata stops
    demo_rate_hz: 15         # Hz, [1, 1000]; navdata rate in bootstrap and demo mode
    full_rate_hz: 200        # Hz, [1, 1000]; navdata rate in full mode
    bootstrap_after_drop: true     # a dropped client must redo the navdata_demo handshake
    initial_session_id: "00000000"  # 8 hex digits; a multi-config session left active by another tool
    takeoff_s: 2.5           # s, [0.1, 30]; TAKING OFF duration
    takeoff_altitude_m: 1.0  # m, [0.1, 5]; altitude the take-off climbs to
    landing_speed_m_s: 0.5   # m/s, [0.05, 5]; LANDING descent rate
    hover_brake_per_s: 4.0   # 1/s, [0.1, 100]; how hard hover mode (PCMD flag 0) brakes
    battery_pct: 100         # %, [0, 100]; battery at start
    battery_drain_pct_per_min: 8   # %/min, [0, 6000]; while the motors run
    battery_low_pct: 20      # %, [0, 100]; below: state bit 15, no take-off, lands by itself
    model_euler_angle_max: 0.2094  # rad, [0.01, 0.52]; limits plant.model was identified at:
    model_control_vz_max: 0.7      # m/s, [0.05, 2]; the plant's gains scale by
    model_control_yaw: 1.745       # rad/s, [0.1, 6.11]; (drone's CONFIG limit / this)
    navdata_noise:         # std. dev. of the fake drone's sensor noise on navdata; velocity and altitude only airborne
      velocity_m_s: 0      # m/s, [0, 1]; vx, vy (optical flow)
      tilt_deg: 0          # deg, [0, 10]; theta, phi
      altitude_m: 0        # m, [0, 1]; ultrasound
      seed: 1              # [0, 2^30]
  faults:                  # faults quadtrack-sim serve injects; scheduled ones count from the drone's first take-off
    seed: 1                # [0, 2^30]; every random fault draws from this: same seed, same faults
    at:                    # the AT link (daemon -> drone), before the fake drone parses it
      loss_probability: 0        # [0, 1]; each datagram is lost with this probability
      burst_probability: 0       # [0, 1]; per datagram: chance that a burst of losses starts
      burst_length: 10           # datagrams, [1, 100000]; consecutive datagrams one burst loses
      latency_ms: 0              # ms, [0, 10000]; added one-way delay
      jitter_ms: 0               # ms, [0, latency_ms]; the delay varies uniformly by +- this (order kept)
      reorder_probability: 0     # [0, 1]; a datagram is held back reorder_ms more, so later ones overtake it
      reorder_ms: 25             # ms, [0, 10000]
      duplicate_probability: 0   # [0, 1]; the datagram is delivered twice
      corrupt_probability: 0     # [0, 1]; corrupt_bytes bytes of it are altered (XOR a non-zero value)
      corrupt_bytes: 1           # [1, 64]; distinct bytes altered per corrupted datagram
      at_s: -1                   # s, [-1, 86400]; -1 = from start-up; else from this long after the first take-off...
      duration_s: 0              # s, [0, 86400]; ...for this long (0 = to the end)
    navdata:               # the navdata link (drone -> daemon)
      loss_probability: 0        # [0, 1]; each datagram is lost with this probability
      burst_probability: 0       # [0, 1]; per datagram: chance that a burst of losses starts
      burst_length: 10           # datagrams, [1, 100000]; consecutive datagrams one burst loses
      latency_ms: 0              # ms, [0, 10000]; added one-way delay
      jitter_ms: 0               # ms, [0, latency_ms]; the delay varies uniformly by +- this (order kept)
      reorder_probability: 0     # [0, 1]; a datagram is held back reorder_ms more, so later ones overtake it
      reorder_ms: 25             # ms, [0, 10000]
      duplicate_probability: 0   # [0, 1]; the datagram is delivered twice
      corrupt_probability: 0     # [0, 1]; corrupt_bytes bytes of it are altered (XOR a non-zero value)
      corrupt_bytes: 1           # [1, 64]; distinct bytes altered per corrupted datagram
      at_s: -1                   # s, [-1, 86400]; -1 = from start-up; else from this long after the first take-off...
      duration_s: 0              # s, [0, 86400]; ...for this long (0 = to the end)
    mocap:                 # the VRPN report datagrams (UDP; TCP-only links are not affected)
      loss_probability: 0        # [0, 1]; each datagram is lost with this probability
      burst_probability: 0       # [0, 1]; per datagram: chance that a burst of losses starts
      burst_length: 10           # datagrams, [1, 100000]; consecutive datagrams one burst loses
      latency_ms: 0              # ms, [0, 10000]; added one-way delay
      jitter_ms: 0               # ms, [0, latency_ms]; the delay varies uniformly by +- this (order kept)
      reorder_probability: 0     # [0, 1]; a datagram is held back reorder_ms more, so later ones overtake it
      reorder_ms: 25             # ms, [0, 10000]
      duplicate_probability: 0   # [0, 1]; the datagram is delivered twice
      corrupt_probability: 0     # [0, 1]; corrupt_bytes bytes of it are altered (XOR a non-zero value)
      corrupt_bytes: 1           # [1, 64]; distinct bytes altered per corrupted datagram
      at_s: -1                   # s, [-1, 86400]; -1 = from start-up; else from this long after the first take-off...
      duration_s: 0              # s, [0, 86400]; ...for this long (0 = to the end)
    mocap_blackout:        # the VRPN server sends no reports
      at_s: -1             # s, [-1, 86400]; after the first take-off (-1 = never)
      duration_s: 0        # s, [0, 86400]
    navdata_blackout:      # the fake drone sends no navdata (it still obeys AT commands)
      at_s: -1             # s, [-1, 86400]; after the first take-off (-1 = never)
      duration_s: 0        # s, [0, 86400]
    reboot:                # the drone's software restarts: silent, then bootstrap with sequences, config and client forgotten
      at_s: -1             # s, [-1, 86400]; after the first take-off (-1 = never)
      down_s: 1.0          # s, [0, 60]; hears and sends nothing this long
      airborne: true       # true: keeps hovering (take-off level held until a REF is heard); false: a power cycle, set down landed
    wind:                  # the air moves: eq. (3)'s velocity damping acts on the velocity relative to it
      velocity_m_s: [0, 0] # m/s, each [-20, 20]; mean wind, world x and y
      gust_m_s: 0          # m/s, [0, 20]; std. dev. of a gust per axis (first-order Gauss-Markov)
      gust_time_constant_s: 2.0  # s, [0.01, 600]; correlation time of the gust
    battery_sag:           # the battery reading drops at once
      at_s: -1             # s, [-1, 86400]; after the first take-off (-1 = never)
      drop_pct: 0          # %, [0, 100]
    spoof:                 # forged navdata (emergency, battery 0 %, landed) and mocap (displaced) sent to the daemon
      at_s: -1             # s, [-1, 86400]; after the first take-off (-1 = never)
      duration_s: 0        # s, [0, 86400]
      address: 127.0.0.2   # IPv4 they come from (a local address; the real port numbers where free: on 127.0.0.1, the servers' own address, another port)
      offset_m: [1, 0, 0]  # m, each [-1000, 1000]; added to the forged mocap position (world frame)
      seqno_ahead: 0       # [0, 1000000000]; the forged VRPN reports are numbered this far past the true stream's next seqno
      same_port: false     # true | false; the mocap forgeries come from the server's own socket (address and port), ahead of the true report: only the frame check can tell them
      ramp_s: 0            # s, [0, 600]; the mocap offset grows linearly to offset_m over this (0: at once; a slow ramp steers the drone)
  target:                  # a moving target body for mission.type follow: serve publishes it over VRPN, run flies it in-process
    enabled: false         # true | false; default false
    tracker: target        # VRPN tracker name (added to sim.vrpn.trackers); match mocap.extra_trackers and mission.follow.tracker
    path: random_walk      # square | random_walk | csv | ground_robot
    speed_mps: 0.2         # m/s, [0.001, 10]; square: along it; random_walk: the bound; ground_robot: straight-line speed
    max_accel_mps2: 0.5    # m/s^2, [0.001, 100]; random_walk and ground_robot
    seed: 1                # [0, 2^30]; the random walk's and the robot's random choices
    start: [0, 0]          # m, each [-1000, 1000]; the square's first corner, or where the walk / robot starts (inside the area)
    height_m: 0.0          # m, [-100, 100]; z of the target
    yaw_rad: 0             # rad, [-pi, pi]; initial heading
    area_min_m: [-2, -2]   # m, each [-1000, 1000]; x, y corner of the area random_walk and ground_robot stay in
    area_max_m: [2, 2]     # m, each [-1000, 1000]; more than 0.6 m above area_min_m
    square_side_m: 1.5     # m, [0.01, 100]
    csv_file: ""           # path csv: rows t,x,y,z,psi (control's CSV format), relative to the config file
    change_s: 1.0          # s, [0.01, 1000]; random_walk: mean time between acceleration changes
    turn_rate_rad_s: 1.0   # rad/s, [0.01, 100]; ground_robot: turns on the spot at this rate...
    mean_straight_s: 4.0   # s, [0.01, 1000]; ...at random times, this long apart on average (and before leaving the area)
    position_noise_m: 0.0  # m, [0, 1]; std. dev. per axis on the published / observed position
    blackout: {at_s: -1, duration_s: 0}  # s, at_s [-1, 86400], duration_s [0, 86400]; no target pose in this window of target time (-1: never)
    jump:                  # the observed target jumps (a swapped marker set) in this window of target time
      at_s: -1             # s, [-1, 86400]; target time is the flight's in run, since the first take-off in serve
      duration_s: 0        # s, [0, 86400]
      offset_m: [2, 0, 0]  # m, each [-100, 100]; added to the observed position while it lasts
  vrpn:                    # the VRPN server publishing the simulated pose (both modes on one port)
    address: 127.0.0.1     # IPv4 to bind, TCP and UDP (0.0.0.0 = every interface)
    port: 3883             # [0, 65535]; TCP listener and UDP request port (0 = ephemeral)
    rate_hz: 100           # Hz, [1, 1000]; report rate
    trackers:              # each a rigid body (the sender name) with sensors 0..sensors-1, [1, 64]
      - {name: drone1, sensors: 1}
    frame:                 # the mocap frame it publishes in; match mocap.frame to read back the world pose
      up_axis: z           # z | y
      rotation_rpy_deg: [0, 0, 0]  # deg, each [-360, 360]
      offset_m: [0, 0, 0]  # m, each [-1000, 1000]
    position_noise_m: 0.0  # m, [0, 1]; std. dev. per axis added to each report
    yaw_noise_rad: 0.0     # rad, [0, 1]; std. dev. of a rotation about z added to each report
    frame_error: none      # none | yaw_90 | yaw_180 | swap_xy | mirror_x | y_up | tilt_10 | swap_body; a mocap setup mistake in the published pose (navdata stays true)
    frame_error_at_s: 0    # s, [0, 86400]; swap_body: after the first take-off
    frame_error_offset_m: [0.05, 0.05, 0]  # m, each [-100, 100]; swap_body: where the other object rests, from the drone
    dropout_probability: 0.0  # [0, 1]; per tracker and cycle: chance that a dropout starts
    dropout_cycles: 1      # [1, 100000]; report cycles one dropout lasts
    noise_seed: 1          # [0, 2^30]; seed of the noise and dropout generator
    callback_same_source: true  # call back only the address a request came from
    max_links: 256         # [1, 256]; as the reference library

# --- logging: quadtrackd's log and flight logs ------------------------------
logging:
  flight_dir: ""           # one flight-log CSV per flight here (flight-YYYYMMDD-HHMMSS-MISSION.csv, UTC); "" = none
  max_flight_log_mb: 200   # MB, [0.001, 1e6]; cap per flight file (rows past it are dropped and counted)
  flight_log_ring_rows: 4096  # [16, 1048576]; rows buffered for the writer thread (a full ring drops rows, counted)

# --- telemetry: live status for PlotJuggler (UDP server, JSON, "timestamp" field)
telemetry:                 # sent by quadtrackd's service thread from the status snapshot (never the flight thread)
  enabled: false           # true | false; default false
  address: 127.0.0.1       # IPv4 to send to (loopback or a LAN host running PlotJuggler)
  port: 9870               # [1, 65535]; PlotJuggler's UDP server port
  rate_hz: 20              # Hz, [0.1, 1000]; datagrams per second at most
