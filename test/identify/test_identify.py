#!/usr/bin/env python3
"""ctest cases of tools/quadtrack-identify.

usage: test_identify.py CASE --tool TOOL [--sim QUADTRACK_SIM] --config-dir DIR --work DIR
CASE: synthetic | sim-paper | bad-input

Where the known coefficients come from:
- synthetic: a drone simulated here, not by the project's plant: eq. (3) behind
  a delay and a first-order lag, integrated by explicit Euler at 2 kHz, flown
  OPEN LOOP by a multisine and steps (the tool does not rely on the identify
  mission), logged at an irregular 90-110 Hz with 0.3 mm of mocap noise and
  yaw turning, in the flight-log format (pose_* columns last, some hover rows
  that must be skipped). One case has no pose_* columns (an older log): fitted
  to the x, y, z, psi columns instead, and said so.
- sim-paper: quadtrack-sim run flies config/identify.yaml on `paper` plants
  with known mismatch (gain x0.5 .. x4, damping, climb and yaw gains, delay
  0.05 .. 0.2 s, lag 0 .. 0.1 s); the fit must recover every coefficient
  within 5 % and the delay within 10 ms. The snippet is then loaded through
  `extends:` and flown (square-best), which proves it is a valid config.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "support"))
from checks import check, failures, finish, run_tool, sim_run  # noqa: E402

HEADER = ("t,mission_t,mode,result,segment,w_x,w_y,w_z,w_psi,x,y,z,psi,vx,vy,"
          "u_f,u_s,u_z,u_psi,d")
POSE = ",pose_t,pose_x,pose_y,pose_z,pose_psi"

def identify(tool, *args):
    rc, out, err = run_tool(tool, *args)
    if rc != 0:
        raise SystemExit(f"quadtrack-identify {' '.join(args)} failed ({rc}): {err}")
    lines = out.strip().splitlines()
    report = json.loads(lines[-1])
    print(json.dumps({k: report[k] for k in ("model", "delay_s", "lag_s", "notes")}))
    for axis, f in report["axes"].items():
        print(f"  {axis}: {f}")
    return report, "\n".join(lines[:-1]) + "\n"


def within(got, want, rel, what):
    check(got is not None and abs(got - want) <= rel * abs(want),
          f"{what}: {got} against {want} (within {rel:.0%})")


# --- synthetic ---------------------------------------------------------------------

def synthetic_flight(path, gain, damping, climb, yaw_gain, delay, lag, pose_columns=True,
                     seed=3, seconds=40.0):
    rng = np.random.default_rng(seed)
    h = 0.0005
    # Log times: 90-110 Hz, irregular (the daemon ticks on mocap poses).
    t_log = np.cumsum(rng.uniform(0.009, 0.011, int(seconds / 0.0095)))
    t_log = t_log[t_log < seconds]

    def command(t):
        # Open loop: a multisine on every axis plus steps, kept small.
        u = np.array([0.25 * math.sin(1.3 * t) + 0.15 * math.sin(4.1 * t + 1) +
                      (0.2 if (t % 6) < 1 else 0.0),
                      0.2 * math.sin(0.9 * t + 2) + 0.15 * math.sin(5.3 * t) -
                      (0.2 if (t % 7) < 1 else 0.0),
                      0.3 * math.sin(1.7 * t) + 0.1 * math.sin(6.1 * t),
                      0.3 * math.sin(1.1 * t + 0.5) + 0.2 * math.sin(3.7 * t)])
        return u

    hover = (t_log >= 20.0) & (t_log < 21.0)  # a fault: the drone's own hover, u = 0
    u_log = np.array([np.zeros(4) if hv else command(tl) for tl, hv in zip(t_log, hover)])
    # Open loop, so the command in force at every instant is known in advance:
    # the logged tick's command, held (zero before the first), delayed.
    t_fine = np.arange(0.0, t_log[-1] + h, h)
    k = np.searchsorted(t_log, t_fine - delay, side="right") - 1
    u_fine = np.where((k >= 0)[:, None], u_log[np.clip(k, 0, None)], 0.0)
    a = math.exp(-h / lag) if lag > 0 else 0.0
    state = np.array([0.0, 0.0, 1.5, 0.3, 0.0, 0.0])  # x, y, z, psi, vf, vs
    applied = np.zeros(4)
    states = np.empty((len(t_fine), 6))
    for i in range(len(t_fine)):
        states[i] = state
        applied = a * applied + (1 - a) * u_fine[i]
        x, y, z, psi, vf, vs = state
        c, s = math.cos(psi), math.sin(psi)
        state = state + h * np.array([c * vf - s * vs, s * vf + c * vs, climb * applied[2],
                                      yaw_gain * applied[3], damping * vf + gain * applied[0],
                                      damping * vs + gain * applied[1]])
    at = np.clip(np.round(t_log / h).astype(int), 0, len(t_fine) - 1)
    rows = []
    for tl, hv, u, st in zip(t_log, hover, u_log, states[at]):
        noise = rng.normal(0, 0.0003, 3)
        pose = [st[0] + noise[0], st[1] + noise[1], st[2] + noise[2],
                math.atan2(math.sin(st[3]), math.cos(st[3])) + rng.normal(0, 0.002)]
        rows.append((tl, hv, u, pose, st))
    with open(path, "w") as f:
        f.write(HEADER + (POSE if pose_columns else "") + "\n")
        for tl, hover, u, pose, st in rows:
            mode, result = ("hover", "estimate_fault") if hover else ("mission", "ok")
            line = (f"{tl:.4f},{tl:.4f},{mode},{result},0,0,0,1.5,0,"
                    f"{pose[0]:.6f},{pose[1]:.6f},{pose[2]:.6f},{pose[3]:.6f},"
                    f"{st[4]:.6f},{st[5]:.6f},"
                    f"{u[0]:.6f},{u[1]:.6f},{u[2]:.6f},{u[3]:.6f},0")
            if pose_columns:
                line += f",{tl:.4f},{pose[0]:.6f},{pose[1]:.6f},{pose[2]:.6f},{pose[3]:.6f}"
            f.write(line + "\n")


def case_synthetic(args):
    known = dict(velocity_gain=2.1, velocity_damping=-0.8, climb_gain=0.7, yaw_rate_gain=2.4)
    for name, delay, lag, pose_columns in (("synthetic", 0.07, 0.05, True),
                                           ("synthetic-no-pose", 0.12, 0.0, False)):
        path = os.path.join(args.work, name + ".csv")
        synthetic_flight(path, known["velocity_gain"], known["velocity_damping"],
                         known["climb_gain"], known["yaw_rate_gain"], delay, lag, pose_columns)
        r, _ = identify(args.tool, path)
        check(r["source"] == ("pose" if pose_columns else "estimate"),
              f"{name}: fitted to the {r['source']}")
        for key, want in known.items():
            within(r["model"].get(key), want, 0.05, f"{name}: {key}")
        # The vehicle's dead time (both horizontal axes, fitted together: the snippet's),
        # and the climb and yaw axes'. (Each horizontal axis alone is printed, not judged.)
        check(abs(r["delay_s"] - delay) <= 0.010,
              f"{name}: dead time {r['delay_s']} s against {delay} s (10 ms)")
        for axis in ("climb", "yaw"):
            d = r["axes"][axis]["delay_s"]
            check(abs(d - delay) <= 0.010, f"{name}: {axis} delay {d} s against {delay} s (10 ms)")
        check(abs(r["delay_s"] + r["lag_s"] - (delay + lag)) <= 0.010,
              f"{name}: dead time + lag {r['delay_s']} + {r['lag_s']} s against {delay + lag} s")
        check(abs(r["latency_compensation_s"] - (delay + lag)) <= 0.010,
              f"{name}: latency_compensation_s {r['latency_compensation_s']}")
        if not pose_columns:
            check(any("estimate" in n for n in r["notes"]), f"{name}: says it used the estimate")


# --- quadtrack-sim on paper plants -------------------------------------------------

PLANTS = (
    # gain, damping, climb, yaw rate gain, delay, lag, mocap noise
    (2.916, -0.70, 1.30, 1.20, 0.10, 0.10, 0.0),
    (0.729, -0.30, 0.80, 1.60, 0.20, 0.00, 0.0003),
    (5.832, -0.50, 1.00, 2.00, 0.05, 0.05, 0.0),
)


def fly(args, name, config, sets):
    out = os.path.join(args.work, name + ".csv")
    return out, sim_run(args.sim, config, out, sets)


def case_sim_paper(args):
    for i, (gain, damping, climb, yaw, delay, lag, noise) in enumerate(PLANTS):
        name = f"paper-{i}"
        plant = [f"plant.model.velocity_gain={gain}", f"plant.model.velocity_damping={damping}",
                 f"plant.model.climb_gain={climb}", f"plant.model.yaw_rate_gain={yaw}",
                 f"plant.actuation_delay_s={delay}", f"plant.input_lag_s={lag}",
                 f"plant.position_noise_m={noise}", f"plant.noise_seed={i + 7}"]
        flight, summary = fly(args, name, os.path.join(args.config_dir, "identify.yaml"), plant)
        check(summary["hover_ticks"] == 0, f"{name}: the identify flight has no hover tick")
        snippet = os.path.join(args.work, name + ".yaml")
        r, text = identify(args.tool, flight, "--extends",
                           os.path.join(args.config_dir, "square-best.yaml"), "--out", snippet)
        for key, want in (("velocity_gain", gain), ("velocity_damping", damping),
                          ("climb_gain", climb), ("yaw_rate_gain", yaw)):
            within(r["model"].get(key), want, 0.05, f"{name}: {key}")
        check(abs(r["delay_s"] - delay) <= 0.010,
              f"{name}: the vehicle's dead time {r['delay_s']} s against {delay} s (10 ms)")
        for axis in ("climb", "yaw"):
            d = r["axes"][axis]["delay_s"]
            check(abs(d - delay) <= 0.010, f"{name}: {axis} delay {d} s against {delay} s (10 ms)")
        with open(snippet) as f:
            check(f.read() == text, f"{name}: --out holds the snippet printed")
        # The snippet is a config: fly square-best with it on the same plant.
        _, flown = fly(args, name + "-square", snippet, plant)
        check(flown["hover_ticks"] == 0 and flown["solver_faults"] == 0,
              f"{name}: square-best with the snippet flies (rms d {flown['rms_d_m']} m)")


# --- bad input ---------------------------------------------------------------------

def case_bad_input(args):
    def expect_error(what, path, needle):
        rc, out, err = run_tool(args.tool, path)
        lines = err.strip().splitlines()
        check(rc == 1 and out == "" and len(lines) == 1 and needle in lines[0],
              f"{what}: exit {rc}, one line naming the problem: {err.strip()!r}")

    def write(name, text):
        path = os.path.join(args.work, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    expect_error("a missing file", os.path.join(args.work, "nope.csv"), "cannot read")
    expect_error("an empty file", write("empty.csv", ""), "empty file")
    expect_error("no flight columns", write("cols.csv", "t,x,y\n0,0,0\n0.01,0,0\n"),
                 "missing column")
    expect_error("header only", write("header.csv", HEADER + POSE + "\n"), "row")
    rows = "".join(f"{k * 0.01:.2f},0,mission,ok,0,0,0,1.5,0,0,0,1.5,0,0,0,"
                   f"{'x' if k == 50 else '0.1'},0,0,0,0,{k * 0.01:.2f},0,0,1.5,0\n"
                   for k in range(100))
    expect_error("a non-number", write("nan.csv", HEADER + POSE + "\n" + rows), "non-number")
    rows = "".join(f"{(k % 50) * 0.01:.2f},0,mission,ok,0,0,0,1.5,0,0,0,1.5,0,0,0,"
                   f"0.1,0,0,0,0,{k * 0.01:.2f},0,0,1.5,0\n" for k in range(100))
    expect_error("time going back", write("back.csv", HEADER + POSE + "\n" + rows),
                 "not increasing")
    rows = "".join(f"{k * 0.01:.2f},0,mission,ok,0,0,0,1.5,0,0,0,1.5,0,0,0,"
                   f"0.1,0,0,0,0,{k * 0.01:.2f},0,0,1.5,0\n" for k in range(200))
    expect_error("too short to fit", write("short.csv", HEADER + POSE + "\n" + rows), "stretch")
    rows = "".join(f"{k * 0.01:.2f},0,mission,ok,0,0,0,1.5,0,0,0,1.5,0,0,0,"
                   f"0,0,0,0,0,{k * 0.01:.2f},0,0,1.5,0\n" for k in range(1500))
    expect_error("nothing excited", write("still.csv", HEADER + POSE + "\n" + rows),
                 "no axis was excited")
    rows = "".join(f"{k * 0.01:.2f},0,hover,estimate_fault,0,0,0,1.5,0,0,0,1.5,0,0,0,"
                   f"0.3,0,0,0,0,{k * 0.01:.2f},0,0,1.5,0\n" for k in range(1500))
    expect_error("never flown by the controller", write("hover.csv", HEADER + POSE + "\n" + rows),
                 "stretch")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=("synthetic", "sim-paper", "bad-input"))
    p.add_argument("--tool", required=True)
    p.add_argument("--sim")
    p.add_argument("--config-dir", required=True)
    p.add_argument("--work", required=True)
    args = p.parse_args()
    os.makedirs(args.work, exist_ok=True)
    {"synthetic": case_synthetic, "sim-paper": case_sim_paper,
     "bad-input": case_bad_input}[args.case](args)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
