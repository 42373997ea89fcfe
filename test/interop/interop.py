#!/usr/bin/python3
"""ctest entry interop.node-ar-drone: node-ar-drone flies `quadtrack-sim serve` on loopback.

usage: interop.py QUADTRACK_SIM CONFIG

Starts the simulator on 127.0.0.1 with ephemeral ports, runs the client half
(node_ar_drone_interop.js: take off, move, land, every navdata packet parsed) on
the ports it reports, then stops the simulator and reads its counters: the fake
drone must have heard commands, rejected none and refused none as out of
sequence. Exit 0 on success, 1 on failure; 77 (ctest: skipped) with a reason when
node or node_modules is missing, except under CI=true, where the interop test may
not vanish and that is a failure. Every wait is bounded, both children reaped.
"""
import os
import re
import shutil
import signal
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, os.pardir, os.pardir, "tools", "lib"))
from quadtrack_process import Process, assignments, run  # noqa: E402

PORTS = re.compile(r"drone (\S+) at_port=(\d+) navdata_port=(\d+)")
FAKE_DRONE = re.compile(r"fake drone: (\d+) AT datagrams, (\d+) commands, (\d+) rejected, "
                        r"(\d+) out of sequence")


def skip(reason):
    if os.environ.get("CI") == "true":
        print(f"FAIL: {reason} (CI=true: the interop test may not be skipped)")
        return 1
    print(f"SKIPPED: {reason}")
    return 77


def fail(reason):
    print(f"FAIL: {reason}")
    return 1


def main():
    if len(sys.argv) != 3:
        print("usage: interop.py QUADTRACK_SIM CONFIG", file=sys.stderr)
        return 2
    sim, config = sys.argv[1:]
    node = shutil.which("node")
    if node is None:
        return skip("node is not installed (Debian package nodejs)")
    if not os.path.isfile(os.path.join(HERE, "node_modules", "ar-drone", "package.json")):
        return skip("node-ar-drone is not installed; run: npm ci --prefix test/interop "
                    "--ignore-scripts")
    with Process([sim, "serve", "--config", config, "--duration", "40"] + assignments(
            ["drone.host=127.0.0.1", "drone.at_port=0", "drone.navdata_port=0", "sim.vrpn.port=0",
             "sim.drone.takeoff_s=1.0"])) as serve:
        # 20 s: an ASan build of quadtrack-sim on a loaded machine took over 5 s to start.
        line = serve.wait_line(PORTS.pattern, timeout=20)
        if line is None:
            return fail("quadtrack-sim serve reported no ports within 20 s: "
                        + serve.text("stderr")[-500:])
        host, at, navdata = PORTS.search(line).groups()
        if host != "127.0.0.1":
            return fail(f"fake drone is not on loopback: {host}")
        client = run([node, os.path.join(HERE, "node_ar_drone_interop.js"), at, navdata],
                     timeout=45)
        sys.stdout.write(client.stdout)
        sys.stdout.write(client.stderr)
        if serve.poll() is not None:
            return fail(f"quadtrack-sim serve exited early ({serve.poll()})")
        status = serve.stop(signal.SIGTERM, timeout=5)
        for stream in ("stdout", "stderr"):
            for text in serve.lines(stream):
                print(f"sim: {text}")
    if client.timed_out:
        return fail("the node-ar-drone client did not finish within 45 s")
    if client.returncode != 0:
        return fail(f"the node-ar-drone client failed (exit {client.returncode})")
    if status != 0:
        return fail(f"quadtrack-sim serve exited with {status}")
    m = FAKE_DRONE.search(serve.text("stdout") + serve.text("stderr"))
    if not m:
        return fail("quadtrack-sim serve printed no fake drone counters")
    datagrams, commands, rejected, out_of_sequence = (int(g) for g in m.groups())
    if not (datagrams > 0 and commands > 0):
        return fail(f"the fake drone heard {commands} commands")
    if rejected != 0:
        return fail(f"the fake drone rejected {rejected} AT commands")
    if out_of_sequence != 0:
        return fail(f"the fake drone refused {out_of_sequence} commands as out of sequence")
    print(f"PASS: node-ar-drone flew the fake drone ({commands} AT commands, 0 rejected, "
          "0 out of sequence)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
