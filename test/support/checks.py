"""The Python tests' verdicts and the programs they run (test/*/test_*.py).

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                                    "support"))
    from checks import check, finish, run_tool

check() prints `ok   what` or `FAIL what` and counts the failures; finish() prints
how many failed and returns the exit status. Programs run through
tools/lib/quadtrack_process.py: bounded, reaped, all they printed kept.
"""
import os
import sys

TOOLS_LIB = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                                          os.pardir, "tools", "lib"))
if TOOLS_LIB not in sys.path:
    sys.path.append(TOOLS_LIB)  # after any --lib a test put first

failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)
    return condition


def finish():
    """The exit status: 1 (with the count) if a check failed, else 0."""
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    return 0


def run(args, timeout=600, **kwargs):
    """(status, stdout, stderr) of a program run to its end; status None if it was killed
    at `timeout` s."""
    import quadtrack_process
    r = quadtrack_process.run(args, timeout, **kwargs)
    return r.returncode, r.stdout, r.stderr


def run_tool(tool, *args, timeout=600):
    """A Python tool of tools/, run by this interpreter (Debian's, with numpy)."""
    return run([sys.executable, tool, *args], timeout)


def sim_run(sim, config, out, sets=(), timeout=600):
    """`quadtrack-sim run --config CONFIG --out OUT --set ...`: its JSON summary (the
    last stdout line); a failure ends the test with the reason."""
    import json
    import quadtrack_process
    cmd = [sim, "run", "--config", config, "--out", out, *quadtrack_process.assignments(sets)]
    rc, stdout, stderr = run(cmd, timeout)
    if rc != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({'timed out' if rc is None else rc}): "
                         f"{stderr}")
    return json.loads(stdout.strip().splitlines()[-1])
