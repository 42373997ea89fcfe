#!/usr/bin/python3
"""ctest cases of tools/plot_flight.py (Debian's python3 with matplotlib, Agg).

usage: test_plot_flight.py CASE --tool PLOT --sim QUADTRACK_SIM [--daemon QUADTRACKD]
                           [--replay QUADTRACK_REPLAY] --config-dir DIR --work DIR
CASE:
  sim-overlay  two simulated flights (the square without and with TPC) overlaid:
               a PNG and a PDF, and a table row per mission segment of each
  daemon       quadtrackd --record flies the square against quadtrack-sim serve;
               the report of its flight log, the replay of its capture and an
               in-process simulator flight of the same mission, overlaid
  bad-csv      missing columns, an empty file, a header without rows, text in a
               number column, a missing file: one line on stderr, exit 1, no file
Exits 77 (skipped) when matplotlib is missing.
"""
import argparse
import os
import shutil
import signal
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "support"))
from checks import check, failures, run, run_tool as plot, sim_run  # noqa: E402
from quadtrack_process import Process, assignments as sets  # noqa: E402

SQUARE = ["mission.type=square", "mission.square.side_m=0.5", "mission.square.speed_mps=0.25",
          "mission.square.altitude_m=1.3"]


def check_report(tool, csvs, work, name, labels=None, expect_rows=None):
    """Renders PNG and PDF; checks the files and the printed table."""
    png, pdf = os.path.join(work, name + ".png"), os.path.join(work, name + ".pdf")
    extra = []
    for label in labels or []:
        extra += ["--label", label]
    rc, out, err = plot(tool, *csvs, "-o", png, "--title", name, *extra)
    check(rc == 0, f"{name}: PNG rendered (rc {rc}) {err.strip()}")
    with open(png, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{name}: a PNG file")
    check(os.path.getsize(png) > 50000, f"{name}: PNG of {os.path.getsize(png)} bytes")
    rc, out_pdf, err = plot(tool, *csvs, "--pdf", "-o", pdf, *extra)
    check(rc == 0, f"{name}: PDF rendered (rc {rc}) {err.strip()}")
    with open(pdf, "rb") as f:
        check(f.read(5) == b"%PDF-", f"{name}: a PDF file")
    rows = [line.split() for line in out.splitlines()[1:] if not line.startswith("plot_flight:")]
    for label in labels or []:
        mine = [r for r in rows if r[0] == label]
        segments = [r for r in mine if r[1].isdigit()]
        check(len(segments) >= (expect_rows or 4),
              f"{name}: {label}: a table row per segment ({len(segments)})")
        totals = [r for r in mine if r[1] == "mission"]
        check(len(totals) == 1 and 0 < float(totals[0][5]) < 1.0,
              f"{name}: {label}: the mission's RMS d ({totals[0][5] if totals else '-'})")
    return rows


def case_sim_overlay(args):
    a = os.path.join(args.work, "square.csv")
    b = os.path.join(args.work, "square-tpc.csv")
    sim_run(args.sim, os.path.join(args.config_dir, "square.yaml"), a, ["mission.duration_s=34"])
    sim_run(args.sim, os.path.join(args.config_dir, "square-tpc.yaml"), b,
            ["mission.duration_s=34"])
    rows = check_report(args.tool, [a, b], args.work, "sim-overlay",
                        labels=["no-TPC", "TPC"])
    tpc = [r for r in rows if r[0] == "TPC" and r[1] == "mission"]
    plain = [r for r in rows if r[0] == "no-TPC" and r[1] == "mission"]
    if tpc and plain:
        check(float(tpc[0][5]) < float(plain[0][5]),
              f"TPC tracks better: RMS d {tpc[0][5]} < {plain[0][5]}")


def case_daemon(args):
    config = os.path.join(args.config_dir, "sim.yaml")
    with Process([args.sim, "serve", "--config", config, "--duration", "90",
                  *sets(["drone.at_port=0", "drone.navdata_port=0", "sim.vrpn.port=0",
                         "sim.drone.takeoff_s=1.0"])]) as serve:
        first = serve.wait_line(r"at_port=\d+ navdata_port=\d+ vrpn_port=\d+", timeout=20)
        if first is None:
            raise SystemExit("quadtrack-sim serve did not report its ports within 20 s: "
                             + serve.text("stderr")[-500:])
        ports = dict(kv.split("=") for kv in first.split() if "=" in kv)
        client = [f"drone.at_port={ports['at_port']}",
                  f"drone.navdata_port={ports['navdata_port']}",
                  f"mocap.tracker=drone1@127.0.0.1:{ports['vrpn_port']}"]
        pcap = os.path.join(args.work, "flight.pcap")
        flights = os.path.join(args.work, "flights")
        os.makedirs(flights, exist_ok=True)
        rc, _, _ = run([args.daemon, "--config", config, "--record", pcap,
                        *sets(client + SQUARE + ["daemon.autostart=true",
                                                 "daemon.exit_when_landed=true",
                                                 f"daemon.socket={args.work}/ctl.sock",
                                                 f"logging.flight_dir={flights}"])], timeout=120)
        check(rc == 0, f"quadtrackd flew and landed (rc {rc})")
        serve.stop(signal.SIGTERM, timeout=10)
    logs = [os.path.join(flights, f) for f in os.listdir(flights) if f.endswith(".csv")]
    check(len(logs) == 1, f"one flight log ({len(logs)})")
    if not logs:
        return
    replayed = os.path.join(args.work, "replay.csv")
    rc, _, err = run([args.replay, "--config", config, "--pcap", pcap, "--out", replayed,
                      *sets(client + SQUARE + ["daemon.autostart=true"])], timeout=120)
    check(rc == 0, f"quadtrack-replay (rc {rc}) {err.strip()}")
    sim = os.path.join(args.work, "sim.csv")
    sim_run(args.sim, config, sim, SQUARE + ["mission.duration_s=8",
                                             "sim.flight.initial_state=[0, 0, 1.3, 0, 0, 0]"])
    # The daemon's t starts at its first pose, the simulator's at the mission: mission time.
    rc, out, err = plot(args.tool, logs[0], replayed, sim, "--time", "mission_t",
                        "--label", "daemon", "--label", "replay", "--label", "sim",
                        "-o", os.path.join(args.work, "daemon-replay-sim.png"))
    check(rc == 0, f"daemon + replay + sim overlaid (rc {rc}) {err.strip()}")
    check_report(args.tool, [logs[0], replayed], args.work, "daemon",
                 labels=["daemon", "replay"])


def case_bad_csv(args):
    w = args.work
    good_header = ("t,mission_t,mode,result,segment,w_x,w_y,w_z,w_psi,x,y,z,psi,"
                   "u_f,u_s,u_z,u_psi,d")
    files = {
        "missing-columns.csv": ("t,x,y\n0,0,0\n", "missing columns"),
        "empty.csv": ("", "empty"),
        "header-only.csv": (good_header + "\n", "no rows"),
        "text.csv": (good_header + "\n" + "0,0,mission,ok,0,0,0,1,0,abc,0,1,0,0,0,0,0,0\n",
                     "not numeric"),
        "ragged.csv": (good_header + "\n0,0,mission\n", "fields"),
    }
    for name, (text, expect) in files.items():
        path = os.path.join(w, name)
        with open(path, "w") as f:
            f.write(text)
        out = os.path.join(w, name + ".png")
        rc, stdout, err = plot(args.tool, path, "-o", out)
        lines = err.strip().splitlines()
        check(rc == 1 and len(lines) == 1 and expect in err and name in err,
              f"{name}: one line naming it and saying '{expect}' (rc {rc}: {err.strip()})")
        check(not os.path.exists(out), f"{name}: nothing written")
    rc, _, err = plot(args.tool, os.path.join(w, "absent.csv"), "-o", os.path.join(w, "x.png"))
    check(rc == 1 and len(err.strip().splitlines()) == 1 and "absent.csv" in err,
          f"a missing file: one line naming it ({err.strip()})")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case", choices=("sim-overlay", "daemon", "bad-csv"))
    parser.add_argument("--tool", required=True)
    parser.add_argument("--sim", required=True)
    parser.add_argument("--daemon")
    parser.add_argument("--replay")
    parser.add_argument("--config-dir", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("skipped: no matplotlib for this python3")
        return 77
    shutil.rmtree(args.work, ignore_errors=True)  # a fresh directory for each run
    os.makedirs(args.work)
    start = time.time()
    {"sim-overlay": case_sim_overlay, "daemon": case_daemon, "bad-csv": case_bad_csv}[
        args.case](args)
    print(f"{args.case}: {len(failures)} failure(s) in {time.time() - start:.1f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
