#!/usr/bin/python3
"""ctest entry tools.quadtrack_process: tools/lib/quadtrack_process.py on small children.

usage: test_quadtrack_process.py [--lib DIR]   (DIR: where quadtrack_process.py is;
                                                default: tools/lib of this source tree)

The children are this Python running a few lines of its own: one that prints and
exits, one that hangs (and ignores SIGTERM) and is killed at the bound, one whose
last line comes just before EOF (after a lot of output, with and without a final
newline), one that exits non-zero, one killed by a signal, and a script that
leaves a child running at its exit. No timing is asserted: only that each wait
returned and what it returned (the elapsed seconds are printed).
"""
import argparse
import os
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, os.pardir, "support"))
from checks import check, failures  # noqa: E402  (it imports no quadtrack_process itself)


def py(code):
    return [sys.executable, "-c", code]


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def reaped(p):
    """The child is gone and waited for: no zombie (our waitpid has nothing left to collect)."""
    try:
        return os.waitpid(p.pid, os.WNOHANG) is None
    except ChildProcessError:
        return True


def case_prints_and_exits(qp, work):
    r = qp.run(py("print('one'); print('two', flush=True); import sys; "
                  "print('to stderr', file=sys.stderr)"), timeout=30)
    check(r.returncode == 0 and not r.timed_out, f"run: exit 0, not timed out ({r})")
    check(r.stdout == "one\ntwo\n", f"run: stdout as printed: {r.stdout!r}")
    check(r.stderr == "to stderr\n", f"run: stderr as printed: {r.stderr!r}")

    out_copy = os.path.join(work, "prints.out")
    p = qp.Process(py("import time\nfor i in range(5): print('line', i, flush=True)\n"
                      "print('ports at_port=1234 navdata_port=5', flush=True)\ntime.sleep(0.2)"),
                   stdout_path=out_copy)
    line = p.wait_line(r"at_port=(\d+)", timeout=30)
    check(line == "ports at_port=1234 navdata_port=5", f"wait_line: the matching line {line!r}")
    check(p.wait_line(timeout=30) == "line 0", "wait_line(None): the first line")
    status = p.wait(30)
    check(status == 0, f"wait: exit status 0 ({status})")
    check(p.lines() == [f"line {i}" for i in range(5)] + ["ports at_port=1234 navdata_port=5"],
          f"lines: all six ({len(p.lines())})")
    check(p.wait_line("never printed", timeout=30) is None,
          "wait_line after EOF: None at once for a line that never came")
    check(p.stop() == 0 and reaped(p), "stop after the exit: its status, reaped")
    with open(out_copy) as f:
        check(f.read() == p.text(), "stdout_path: the copy holds what was printed")

    p = qp.Process(py("import sys; print(sys.stdin.read().upper(), end='')"),
                   stdin_text="hello\nworld\n")
    check(p.wait(30) == 0 and p.text() == "HELLO\nWORLD\n",
          f"stdin_text: given to the child ({p.text()!r})")
    p.stop()

    r = qp.run(py("import sys; sys.stdout.buffer.write(b'bad \\xff\\xfe bytes\\n')"), timeout=30)
    check(r.returncode == 0 and r.stdout == "bad \ufffd\ufffd bytes\n",
          f"invalid UTF-8 read as U+FFFD, no exception: {r.stdout!r}")


HANG = ("import signal, sys, time\n"
        "signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
        "print('started', flush=True)\n"
        "print('on stderr', file=sys.stderr, flush=True)\n"
        "time.sleep(600)\n")


def case_hangs(qp, work):
    p = qp.Process(py(HANG))
    check(p.wait_line("started", timeout=30) == "started", "the hanging child started")
    started = time.monotonic()
    check(p.wait_line("a line it never prints", timeout=0.5) is None,
          "wait_line: None at its bound while the child runs")
    check(p.wait(0.3) is None and p.poll() is None, "wait: None at its bound, still running")
    status = p.stop(signal.SIGTERM, timeout=0.5)  # ignored: SIGKILL after 0.5 s
    print(f"     (wait_line, wait and stop returned after {time.monotonic() - started:.2f} s)")
    check(status == -signal.SIGKILL, f"stop: SIGTERM ignored, killed at the bound ({status})")
    check(reaped(p) and not alive(p.pid), "stop: the child is reaped")
    check(p.lines("stderr") == ["on stderr"], f"stderr kept after the kill: {p.lines('stderr')}")
    check(p.stop() == status, "stop again: the same status")

    r = qp.run(py(HANG), timeout=1.0)
    check(r.timed_out and r.returncode is None,
          f"run: killed at its bound, status unknown (None): {r}")
    check(r.stdout == "started\n" and r.stderr == "on stderr\n",
          f"run: what it printed before the bound is kept ({r.stdout!r}, {r.stderr!r})")

    # A child that never reads the (large) stdin it is given: the bound still holds.
    r = qp.run(py("import time; time.sleep(600)"), timeout=0.5, stdin_text="x" * (8 << 20))
    check(r.timed_out, "run: a child not reading its stdin is killed at the bound")


def case_last_line(qp, work):
    # 20000 lines, then a last one without a newline, written just before _exit (no
    # flush at exit, nothing after it): every line must be there.
    code = ("import os\n"
            "os.write(1, b''.join(b'row %d\\n' % i for i in range(20000)))\n"
            "os.write(2, b'err first\\nerr last')\n"
            "os.write(1, b'the last line')\n"
            "os._exit(0)\n")
    p = qp.Process(py(code))
    status = p.wait(30)
    lines = p.lines()
    check(status == 0 and len(lines) == 20001, f"all 20001 lines read ({len(lines)})")
    check(lines[-1] == "the last line" and lines[-2] == "row 19999",
          f"the last line, without a newline, kept: {lines[-2:]}")
    check(p.lines("stderr") == ["err first", "err last"], f"stderr too: {p.lines('stderr')}")
    check(p.wait_line("^the last line$", timeout=30) == "the last line",
          "wait_line finds the last line")
    p.stop()

    r = qp.run(py("import os; os.write(1, b'a\\nb\\n'); os._exit(0)"), timeout=30)
    check(r.stdout == "a\nb\n", f"a final newline is kept as written: {r.stdout!r}")

    # The last line comes just before a kill: read too.
    p = qp.Process(py("import os, signal\nos.write(1, b'before the signal')\n"
                      "os.kill(os.getpid(), signal.SIGKILL)\n"))
    status = p.wait(30)
    check(status == -signal.SIGKILL and p.lines() == ["before the signal"],
          f"the line before a SIGKILL: {p.lines()} (status {status})")
    p.stop()


def case_exit_nonzero(qp, work):
    r = qp.run(py("import sys; print('why', file=sys.stderr); sys.exit(3)"), timeout=30)
    check(r.returncode == 3 and not r.timed_out and r.stderr == "why\n",
          f"run: exit 3 and its stderr ({r}, {r.stderr!r})")
    p = qp.Process(py("import sys; print('bye'); sys.exit(78)"))
    check(p.wait(30) == 78 and p.poll() == 78, "wait: exit 78")
    check(p.stop(signal.SIGKILL) == 78, "stop after a non-zero exit: its status, no signal")
    check(p.lines() == ["bye"], f"its output: {p.lines()}")
    try:
        qp.run([os.path.join(work, "no-such-program")], timeout=30)
        check(False, "a program that is not there raises")
    except OSError as e:
        check(True, f"a program that is not there raises OSError ({type(e).__name__})")


def case_exit_reaps(qp, work, lib):
    # A script that leaves a hanging child behind: the module kills it at the script's exit.
    code = (f"import sys; sys.path.insert(0, {lib!r})\n"
            "import quadtrack_process as qp\n"
            "p = qp.Process([sys.executable, '-c', 'import time; time.sleep(600)'])\n"
            "print(p.pid, flush=True)\n")
    r = qp.run(py(code), timeout=60)
    pid = int(r.stdout.strip()) if r.stdout.strip().isdigit() else None
    check(r.returncode == 0 and pid is not None, f"the script ran ({r}, {r.stderr.strip()!r})")
    if pid is not None:
        gone = not alive(pid)
        check(gone, f"its child {pid} did not outlive it")
        if not gone:
            os.kill(pid, signal.SIGKILL)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lib", default=os.path.join(HERE, os.pardir, os.pardir, "tools", "lib"))
    p.add_argument("--work", default=None)
    args = p.parse_args()
    lib = os.path.abspath(args.lib)
    sys.path.insert(0, lib)  # before checks.py's tools/lib: the copy under test is the one used
    import quadtrack_process as qp
    print(f"quadtrack_process from {qp.__file__}")
    work = args.work or os.path.join(HERE, "work")
    os.makedirs(work, exist_ok=True)
    for name, case in (("prints and exits", case_prints_and_exits), ("hangs", case_hangs),
                       ("last line before EOF", case_last_line),
                       ("exits non-zero", case_exit_nonzero)):
        print(f"-- {name}")
        case(qp, work)
    print("-- a script's exit")
    case_exit_reaps(qp, work, lib)
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
