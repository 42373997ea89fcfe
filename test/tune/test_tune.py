#!/usr/bin/env python3
"""ctest cases of tools/quadtrack-tune.

usage: test_tune.py CASE --tool TOOL [--sim QUADTRACK_SIM] [--quadtrackd QUADTRACKD]
                    --config-dir DIR --work DIR
CASE: synthetic | sim-kinematic | sim-paper | bad-input

Where the fitted T and delay come from:
- synthetic: the flight is an exact PT1 + dead time (the tool's own model) on
  the paper's square, written in the flight-CSV format with 1 mm noise; T and L
  are the ones the test set.
- sim-kinematic: quadtrack-sim on a plant whose velocity follows the input
  within 20 ms (model = plant: velocity_damping -50, velocity_gain 50), so the
  closed loop w -> x is first order. Its gain is the NMPC's: the discrete
  finite-horizon LQ gain of the configured OCP (the CGMRES discretisation:
  forward Euler, N stages, stage cost dt (e'Qe + u'Ru), bounds inactive) gives
  u = k1 (w - x) - k2 v and a ramp lag v0 (k2 - a/b) / k1 = v0 T_ramp (eq. 14).
  A plant actuation delay d makes the closed loop exp(-L s)/(1 + T s) with
  L = d + 20 ms velocity lag + 5 ms (half a 100 Hz tick, the command is held)
  and T = T_ramp - L (the ramp lag is the sum of the two).
- sim-paper: the paper's plant and model (eq. 3). Its closed loop is second
  order, which a PT1 + delay fit splits between T and L; their sum is the ramp
  time constant of eq. (14), known from the same LQ gain (0.819 m lag at
  0.2 m/s, T_ramp = 4.09 s; the simulator flies 0.821 m).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "support"))
from checks import check, finish, run, run_tool as run_python, sim_run  # noqa: E402

HEADER = ("t,mission_t,mode,fault,segment,w_x,w_y,w_z,w_psi,x_des_x,x_des_y,x_des_z,x_des_psi,"
          "x_des_vx,x_des_vy,x,y,z,psi,vx,vy,u_f,u_s,u_z,u_psi,d,solve_us,residual,iterations,"
          "nmpc_status,estimate_status,pose_age_s,tpc_shift_x,tpc_shift_y,tpc_clamped")

QUADTRACKD = None  # --quadtrackd: the schema the tool takes its gain bound from
SIM = None         # --sim: the quadtrack-sim whose `tpc` the tool predicts with


def run_tool(tool, *args):
    extra = ["--quadtrackd", QUADTRACKD] if QUADTRACKD and "--quadtrackd" not in args else []
    if SIM and "--quadtrack-sim" not in args:
        extra += ["--quadtrack-sim", SIM]
    return run_python(tool, *args, *extra)


def tune(tool, *args):
    rc, out, err = run_tool(tool, *args)
    if rc != 0:
        raise SystemExit(f"quadtrack-tune {' '.join(args)} failed ({rc}): {err}")
    lines = out.strip().splitlines()
    check(len(lines) == 1, f"one JSON line on stdout (got {len(lines)})")
    return json.loads(lines[-1])


# --- synthetic flights ---------------------------------------------------------

def square_reference(t, side=1.5, speed=0.2):
    leg = side / speed
    corners = np.array([[0, 0], [side, 0], [side, side], [0, side], [0, 0]], dtype=float)
    seg = np.minimum((t // leg).astype(int), 3)
    frac = np.clip((t - seg * leg) / leg, 0, 1)
    p = corners[seg] + (corners[seg + 1] - corners[seg]) * frac[:, None]
    seg = np.where(t >= 4 * leg, 4, seg)
    return p, seg


def pt1_dead_time(w, t_fine, T, L):
    """Exact PT1 of the delayed, piecewise-linear w, by fine steps."""
    wd = np.interp(t_fine - L, t_fine, w, left=w[0])
    x = np.empty_like(w)
    x[0] = w[0]
    h = t_fine[1] - t_fine[0]
    a = math.exp(-h / T)
    for k in range(1, len(w)):
        x[k] = a * x[k - 1] + (1 - a) * 0.5 * (wd[k - 1] + wd[k])
    return x


def write_flight(path, t, seg, w, x, shift=None, rows=None):
    rng = np.random.default_rng(7)
    n = len(t) if rows is None else rows
    with open(path, "w") as f:
        f.write(HEADER + "\n")
        for k in range(n):
            px = x[k, 0] + rng.normal(0, 0.001)
            py = x[k, 1] + rng.normal(0, 0.001)
            sx, sy = (0.0, 0.0) if shift is None else shift[k]
            d = math.hypot(w[k, 0] - px, w[k, 1] - py)
            f.write(f"{t[k]:.4f},{t[k]:.4f},mission,none,{seg[k]},{w[k,0]:.6f},{w[k,1]:.6f},1.5,0,"
                    f"{w[k,0]+sx:.6f},{w[k,1]+sy:.6f},1.5,0,0,0,{px:.6f},{py:.6f},1.5,0,0,0,"
                    f"0,0,0,0,{d:.6f},10,1e-3,5,ok,ok,0,{sx:.6f},{sy:.6f},0\n")


def case_synthetic(args):
    fine = 10  # samples per 10 ms row
    t_fine = np.arange(0, 35.0 + 1e-9, 0.01 / fine)
    w_fine, seg_fine = square_reference(t_fine)
    for T_x, T_y, L in ((2.0, 3.0, 0.0), (1.0, 1.5, 0.08), (4.0, 2.5, 0.15), (0.3, 0.4, 0.05)):
        x_fine = np.column_stack([pt1_dead_time(w_fine[:, 0], t_fine, T_x, L),
                                  pt1_dead_time(w_fine[:, 1], t_fine, T_y, L)])
        path = os.path.join(args.work, f"synthetic-{T_x}-{T_y}-{L}.csv")
        write_flight(path, t_fine[::fine], seg_fine[::fine], w_fine[::fine], x_fine[::fine])
        r = tune(args.tool, path)
        for c, T in (("x", T_x), ("y", T_y)):
            check(abs(r["T_s"][c] - T) <= 0.10 * T,
                  f"synthetic T_{c} = {T} s, L = {L} s: fitted {r['T_s'][c]} s (10 %)")
        check(abs(r["delay_s"] - L) <= 0.020, f"synthetic L = {L} s: fitted {r['delay_s']} s (20 ms)")
    schema_bounds_gains(args, path, r)


def schema_bounds_gains(args, path, r):
    """The gain bound is the daemon's (quadtrackd --print-schema), not a copy: a
    quadtrackd whose schema allows at most 0.5 gets proposals within 0.5."""
    bound = 0.5
    check(max(r["kp"]["x"], r["ki"]["x"], r["kp"]["y"], r["ki"]["y"]) > bound,
          f"with the real schema a gain is above {bound}: {r['kp']}, {r['ki']}")
    fake = os.path.join(args.work, "fake-quadtrackd")
    keys = [{"key": f"control.tpc.{c}.{g}", "type": "number", "default": 0, "min": 0,
             "max": bound} for c in "xy" for g in ("kp", "ki")]
    keys.append({"key": "control.tpc.max_shift_m", "type": "number", "default": 1.0, "min": 0,
                 "max": 100})
    with open(fake, "w") as f:
        f.write(f"#!{sys.executable}\nprint({json.dumps(json.dumps({'keys': keys}))})\n")
    os.chmod(fake, 0o755)
    bounded = tune(args.tool, path, "--quadtrackd", fake)
    check(max(bounded["kp"]["x"], bounded["ki"]["x"], bounded["kp"]["y"], bounded["ki"]["y"])
          <= bound + 1e-9, f"with a schema bound of {bound}: {bounded['kp']}, {bounded['ki']}")
    rc, out, err = run_tool(args.tool, path, "--quadtrackd", os.path.join(args.work, "nope"))
    check(rc == 1 and out == "" and "--print-schema" in err and len(err.strip().splitlines()) == 1,
          f"a quadtrackd that is not there: exit {rc}, one line: {err.strip()!r}")
    # The prediction is quadtrack-sim's (the C++ TPC): without it, no proposal.
    rc, out, err = run_tool(args.tool, path, "--quadtrack-sim", os.path.join(args.work, "nope"))
    check(rc == 1 and out == "" and "--quadtrack-sim" in err and len(err.strip().splitlines()) == 1,
          f"a quadtrack-sim that is not there: exit {rc}, one line: {err.strip()!r}")
    broken = os.path.join(args.work, "broken-quadtrack-sim")
    with open(broken, "w") as f:
        f.write(f"#!{sys.executable}\nimport sys\nprint('tpc: refused', file=sys.stderr)\n"
                "sys.exit(3)\n")
    os.chmod(broken, 0o755)
    rc, out, err = run_tool(args.tool, path, "--quadtrack-sim", broken)
    check(rc == 1 and out == "" and "exit 3" in err and "tpc: refused" in err and
          len(err.strip().splitlines()) == 1,
          f"a quadtrack-sim tpc that fails: exit {rc}, one line: {err.strip()!r}")


# --- simulated flights ------------------------------------------------------------

def lq_gain(a, b, q, qv, r, rd, horizon_s, steps):
    """u = -K [x - x_des, v]: the first-stage gain of the discrete finite-horizon LQ
    problem the CGMRES solves (forward Euler, stage cost dt (Q, R), no terminal cost;
    the dummy input of |u| <= 1 adds about r_d / 2 to R at small u)."""
    h = horizon_s / steps
    A = np.array([[1, h], [0, 1 + a * h]])
    B = np.array([[0], [b * h]])
    Q = h * np.diag([q, qv])
    R = np.array([[h * (r + rd / 2)]])
    P = np.zeros((2, 2))
    for _ in range(steps):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ A - A.T @ P @ B @ K
    return K[0]


def ramp_time_constant(a, b, q, qv, r, horizon_s, steps):
    k1, k2 = lq_gain(a, b, q, qv, r, 0.01, horizon_s, steps)
    return (k2 - a / b) / k1


def fly(args, name, config, sets):
    out = os.path.join(args.work, name + ".csv")
    sim_run(args.sim, os.path.join(args.config_dir, config), out, sets)
    return out


KINEMATIC = ["model.velocity_damping=-50", "model.velocity_gain=50",
             "plant.model.velocity_damping=-50", "plant.model.velocity_gain=50",
             "control.nmpc.steps=100", "control.nmpc.horizon_alpha=1000",
             "control.nmpc.gmres_iterations=10", "control.nmpc.q=[1, 4, 8, 3, 1.5, 1.5]"]


def case_sim_kinematic(args):
    T_ramp = {"x": ramp_time_constant(-50, 50, 1, 1.5, 1.5, 1.0, 100),
              "y": ramp_time_constant(-50, 50, 4, 1.5, 1.5, 1.0, 100)}
    print(f"LQ ramp time constants: x {T_ramp['x']:.3f} s, y {T_ramp['y']:.3f} s")
    for d in (0.0, 0.05, 0.12):
        L = d + 0.020 + 0.005
        flight = fly(args, f"kinematic-{d}", "square.yaml",
                     KINEMATIC + [f"plant.actuation_delay_s={d}", "mission.duration_s=40"])
        r = tune(args.tool, flight)
        print(json.dumps(r))
        for c in ("x", "y"):
            T = T_ramp[c] - L
            check(abs(r["T_s"][c] - T) <= 0.10 * T,
                  f"kinematic plant, delay {d} s: T_{c} = {T:.3f} s known, fitted {r['T_s'][c]}")
        check(abs(r["delay_s"] - L) <= 0.020,
              f"kinematic plant, delay {d} s: L = {L:.3f} s known, fitted {r['delay_s']}")


def case_sim_paper(args):
    T_ramp = ramp_time_constant(-0.5092, 1.458, 1, 1.5, 1.5, 1.0, 20)
    flight = fly(args, "paper-ramp", "ramp.yaml", ["control.nmpc.horizon_alpha=1000"])
    r = tune(args.tool, flight, "--plot", os.path.join(args.work, "paper-ramp.png"))
    print(json.dumps(r))
    got = r["T_s"]["x"] + r["delay_s"]
    check(abs(got - T_ramp) <= 0.10 * T_ramp,
          f"paper plant ramp: T + L = {got:.3f} s, eq. (14) time constant {T_ramp:.3f} s (LQ)")
    # The proposal, flown: a TPC flight with the proposed gains is checked against the prediction.
    tpc = fly(args, "paper-ramp-tpc", "ramp.yaml",
              ["control.nmpc.horizon_alpha=1000", "control.tpc.enabled=true",
               f"control.tpc.x.kp={r['kp']['x']}", f"control.tpc.x.ki={r['ki']['x']}"])
    rc = tune(args.tool, flight, "--check", tpc, "--plot", os.path.join(args.work, "check.png"))
    print(json.dumps(rc))
    ck = rc["check"]
    check(abs(ck["kp_flown"]["x"] - r["kp"]["x"]) <= 0.02 * r["kp"]["x"] + 1e-3,
          f"--check recovers the flown K_P {r['kp']['x']}: {ck['kp_flown']['x']}")
    check(ck["measured_rms_d_m"] < 0.5 * r["measured_rms_d_m"],
          f"the proposed gains at least halve the RMS error: {r['measured_rms_d_m']} -> "
          f"{ck['measured_rms_d_m']}")


# --- quadtrack-sim tpc against closed forms ---------------------------------------------

def sim_tpc(args, samples, *options, sets=()):
    """`quadtrack-sim tpc` on samples [(w, segment)]: (status, x, shift, stderr)."""
    stdin = "".join(f"{w!r} {seg}\n" for w, seg in samples)
    cmd = [args.sim, "tpc", *options]
    for s in sets:
        cmd += ["--set", s]
    rc, out, err = run(cmd, 60, stdin_text=stdin)
    values = np.array(out.split(), dtype=float).reshape(-1, 2) if rc == 0 else np.zeros((0, 2))
    return rc, values[:, 0], values[:, 1], err


def case_sim_tpc(args):
    dt, T, L = 0.01, 0.5, 0.05
    a = math.exp(-dt / T)
    # Gains 0: the loop alone. A unit step of w at sample 20 reaches x as
    # 1 - exp(-(t - t_step - L) / T) (exact at the samples for a held input).
    k = np.arange(300)
    w = (k >= 20).astype(float)
    rc, x, shift, err = sim_tpc(args, [(v, 0) for v in w], "--dt", str(dt), "--lag-s", str(T),
                                "--delay-s", str(L),
                                sets=["control.tpc.x.kp=0", "control.tpc.x.ki=0"])
    start = 20 + round(L / dt)
    want = np.where(k >= start, 1.0 - np.exp(-(k - start) * dt / T), 0.0)
    check(rc == 0 and len(x) == len(k), f"gains 0: {len(x)} samples, exit {rc} {err.strip()}")
    if rc == 0:
        check(np.max(np.abs(x - want)) < 1e-12 and not np.any(shift),
              f"gains 0: the step response of PT1 + {L} s dead time "
              f"(largest difference {np.max(np.abs(x - want)):.2g} m), no shift")
    # K_P alone, no delay, w = 1 from x0 = 0: 1 - x_k = (a - (1 - a) K_P)^k, shift K_P (1 - x_k).
    kp = 3.0
    rc, x, shift, err = sim_tpc(args, [(1.0, 0)] * 200, "--dt", str(dt), "--lag-s", str(T),
                                sets=[f"control.tpc.x.kp={kp}", "control.tpc.x.ki=0",
                                      "control.tpc.max_shift_m=100"])
    pole = a - (1 - a) * kp
    want = 1.0 - pole ** np.arange(200)
    check(rc == 0 and np.max(np.abs(x - want)) < 1e-12 and
          np.max(np.abs(shift - kp * (1 - x))) < 1e-12,
          f"K_P {kp}: the closed loop's pole {pole:.6f} (largest difference "
          f"{np.max(np.abs(x - want)) if rc == 0 else float('nan'):.2g} m)")
    # K_I alone on the y channel, a lag so long that x barely moves: the shift is K_I times
    # the sum of e dt since the segment began, this sample's error included, reset at the change.
    ki = 2.0
    segments = [0] * 60 + [1] * 60
    rc, x, shift, err = sim_tpc(args, [(1.0, s) for s in segments], "--dt", str(dt),
                                "--lag-s", "1000", "--channel", "y",
                                sets=["control.tpc.y.kp=0", f"control.tpc.y.ki={ki}",
                                      "control.tpc.max_shift_m=100"])
    if check(rc == 0, f"K_I on y: exit {rc} {err.strip()}"):
        e = 1.0 - x
        want = np.concatenate([ki * dt * np.cumsum(e[:60]), ki * dt * np.cumsum(e[60:])])
        check(np.max(np.abs(shift - want)) < 1e-12 and shift[60] < 0.1 * shift[59],
              f"K_I {ki}: the integral of e dt, reset at the segment change "
              f"(shift {shift[59]:.4f} -> {shift[60]:.4f} m)")
    # At max_shift_m the integrator is frozen (anti-windup): the shift stops growing, and when
    # the error turns it comes back down at once (a wound-up integral, ~1 m s here, would hold
    # it at the limit for a second).
    limit = 0.05
    w_clamp = [1.0] * 100 + [-1.0] * 20
    rc, x, shift, err = sim_tpc(args, [(v, 0) for v in w_clamp], "--dt", str(dt),
                                "--lag-s", "1000", "--x0", "0",
                                sets=["control.tpc.x.kp=0", "control.tpc.x.ki=1",
                                      f"control.tpc.max_shift_m={limit}"])
    if check(rc == 0, f"clamp: exit {rc} {err.strip()}"):
        check(np.max(np.abs(shift)) <= limit and abs(shift[99] - shift[10]) < 1e-3,
              f"clamp {limit} m: |shift| at most the limit ({np.max(np.abs(shift)):.4f} m), "
              f"held from sample 10 to 99 ({shift[10]:.4f} -> {shift[99]:.4f} m)")
        check(shift[110] < 0, "the integrator was frozen while clamped: 10 samples after the "
              f"error turns the shift has crossed 0 ({shift[99]:.4f} -> {shift[110]:.4f} m)")
    # K_P e beyond the limit: the shift is the limit itself.
    rc, x, shift, err = sim_tpc(args, [(1.0, 0)] * 20, "--dt", str(dt), "--lag-s", "1000",
                                sets=["control.tpc.x.kp=1", "control.tpc.x.ki=0",
                                      f"control.tpc.max_shift_m={limit}"])
    check(rc == 0 and np.all(shift == limit),
          f"K_P e = 1 m against a {limit} m limit: the shift is {set(shift.tolist())} m")
    # What it refuses, with one line naming why.
    for what, options, sets, stdin, code, needle in (
            ("a gain out of the schema's range", ["--dt", "0.01", "--lag-s", "1"],
             ["control.tpc.x.kp=1000"], [(0.0, 0)], 78, "control.tpc.x.kp"),
            ("a key not of control.tpc", ["--dt", "0.01", "--lag-s", "1"],
             ["mission.type=hover"], [(0.0, 0)], 64, "control.tpc"),
            ("dt 0", ["--dt", "0", "--lag-s", "1"], [], [(0.0, 0)], 64, "--dt"),
            ("a NaN for w", ["--dt", "0.01", "--lag-s", "1"], [],
             [(0.0, 0), (float("nan"), 0)], 65, "line 2")):
        rc, x, shift, err = sim_tpc(args, stdin, *options, sets=sets)
        check(rc == code and needle in err.splitlines()[0] if err else False,
              f"quadtrack-sim tpc, {what}: exit {rc}: {err.strip().splitlines()[:1]}")


# --- bad input ---------------------------------------------------------------------

def case_bad_input(args):
    def expect_error(what, path, needle, *extra):
        rc, out, err = run_tool(args.tool, path, *extra)
        lines = err.strip().splitlines()
        check(rc != 0 and out == "" and len(lines) == 1 and needle in lines[0],
              f"{what}: exit {rc}, one line naming the problem: {err.strip()!r}")

    empty = os.path.join(args.work, "empty.csv")
    open(empty, "w").close()
    expect_error("empty file", empty, "empty file")

    no_cols = os.path.join(args.work, "no-columns.csv")
    with open(no_cols, "w") as f:
        f.write("t,x,y\n0,0,0\n0.01,0,0\n")
    expect_error("CSV without the flight columns", no_cols, "missing column")

    header_only = os.path.join(args.work, "header-only.csv")
    with open(header_only, "w") as f:
        f.write(HEADER + "\n")
    expect_error("header without rows", header_only, "row")

    t = np.arange(0, 10, 0.01)
    w, seg = square_reference(t)
    x = w - 0.1
    with_tpc = os.path.join(args.work, "with-tpc.csv")
    write_flight(with_tpc, t, seg, w, x, shift=np.full((len(t), 2), 0.2))
    expect_error("a flight with TPC", with_tpc, "TPC was active")

    no_tpc = os.path.join(args.work, "no-tpc.csv")
    write_flight(no_tpc, t, seg, w, x)
    expect_error("--check with a flight without TPC", no_tpc, "TPC was not active",
                 "--check", no_tpc)

    hover = os.path.join(args.work, "hover.csv")
    write_flight(hover, t, np.zeros(len(t), int), np.zeros((len(t), 2)), np.zeros((len(t), 2)))
    expect_error("a reference that does not move", hover, "does not move")

    expect_error("a missing file", os.path.join(args.work, "nope.csv"), "cannot read")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=("synthetic", "sim-kinematic", "sim-paper", "bad-input",
                                    "sim-tpc"))
    p.add_argument("--tool", required=True)
    p.add_argument("--sim")
    p.add_argument("--quadtrackd")
    p.add_argument("--config-dir")
    p.add_argument("--work", required=True)
    args = p.parse_args()
    global QUADTRACKD, SIM
    QUADTRACKD, SIM = args.quadtrackd, args.sim
    os.makedirs(args.work, exist_ok=True)
    {"synthetic": case_synthetic, "sim-kinematic": case_sim_kinematic,
     "sim-paper": case_sim_paper, "bad-input": case_bad_input,
     "sim-tpc": case_sim_tpc}[args.case](args)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
