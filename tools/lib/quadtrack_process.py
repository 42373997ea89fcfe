"""Child processes for quadtrack's Python tools and tests: every wait bounded, every child reaped.

    with Process([sim, "serve", ...], stderr_path="serve.err") as serve:
        ports = serve.wait_line(r"at_port=", timeout=15)   # None: not within 15 s (or it exited)
        ...
        status = serve.stop(signal.SIGTERM, timeout=10)    # SIGKILL after 10 s; reaped

    result = run([quadtrackd, "--print-schema"], timeout=30)
    result.returncode, result.stdout, result.stderr, result.timed_out

A thread per output pipe reads it to the end, so a child never blocks on a full
pipe and no line is lost: the text of a stream is complete (its last line too,
with or without a newline) once the child has been waited for. A stream may also
be copied to a file as it arrives (for the logs a tool keeps). Every wait takes a
timeout; stop() signals, waits, kills after its bound and reaps; a Process still
running when the interpreter exits is killed and reaped then.

Installed beside the Python tools' share folder (share/quadtrack/python) and
imported by tools/scenarios, tools/soak, quadtrack-tune and the tests.
"""
import atexit
import codecs
import os
import re
import select
import signal
import subprocess
import threading
import time

__all__ = ["Process", "Completed", "run", "assignments"]

# How long stop() and the interpreter's exit wait for the readers to see EOF once
# the child is reaped (a grandchild holding the pipe open would stall them).
READER_JOIN_S = 5.0
_CHUNK = 65536

_live = set()
_live_lock = threading.Lock()


def assignments(sets):
    """['a=1', 'b=2'] -> ['--set', 'a=1', '--set', 'b=2'] (the programs' --set options)."""
    out = []
    for s in sets:
        out += ["--set", s]
    return out


def _wait_exit(proc, timeout):
    """proc.wait(timeout), woken by the exit itself where Linux has pidfd_open (Popen.wait
    with a timeout polls, sleeping up to 50 ms a turn: a tool running a short program a
    hundred times would spend most of its time asleep)."""
    if proc.returncode is not None:
        return proc.returncode
    try:
        fd = os.pidfd_open(proc.pid)
    except (AttributeError, OSError):
        return proc.wait(timeout)
    try:
        poller = select.poll()  # not select(): no limit on the descriptor's number
        poller.register(fd, select.POLLIN)
        ready = poller.poll(max(0, int(timeout * 1000 + 0.999)))
    finally:
        os.close(fd)
    if not ready:
        raise subprocess.TimeoutExpired(proc.args, timeout)
    return proc.wait()


class _Stream:
    """One output pipe, read to EOF by a thread: its lines, and a copy in a file if asked."""

    def __init__(self, pipe, copy_path, changed):
        self.pipe = pipe
        self.copy = open(copy_path, "w") if copy_path else None
        self.changed = changed  # the Process's condition: notified on every chunk and at EOF
        self.chunks = []        # the text as read
        self.lines = []         # complete lines, without their newline
        self.partial = ""       # text after the last newline
        self.eof = False
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        # Bytes decoded here: a child printing invalid UTF-8 gets U+FFFD, never an exception.
        decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
        try:
            while True:
                data = os.read(self.pipe.fileno(), _CHUNK)
                text = decoder.decode(data, final=not data)
                self._add(text)
                if not data:
                    break
        except (OSError, ValueError):
            pass  # the pipe closed under us (stop() after a stalled reader): what was read stays
        finally:
            with self.changed:
                if self.partial:  # the last line, without a newline before EOF
                    self.lines.append(self.partial)
                    self.partial = ""
                self.eof = True
                self.pipe.close()
                if self.copy:
                    self.copy.close()
                self.changed.notify_all()

    def _add(self, text):
        if not text:
            return
        with self.changed:
            self.chunks.append(text)
            parts = (self.partial + text).split("\n")
            self.partial = parts.pop()
            self.lines.extend(parts)
            if self.copy:
                self.copy.write(text)
                self.copy.flush()
            self.changed.notify_all()

    def text(self):
        return "".join(self.chunks)


class Process:
    """A child process. stdout and stderr are read by threads (see the module's text);
    stdout_path / stderr_path copy a stream to a file as it arrives. stdin is /dev/null
    unless `stdin_text` is given (written by a thread, then closed)."""

    def __init__(self, args, stdout_path=None, stderr_path=None, stdin_text=None, env=None,
                 cwd=None):
        self.args = [str(a) for a in args]
        self._changed = threading.Condition()
        self._stopped = False
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     stdin=subprocess.DEVNULL if stdin_text is None
                                     else subprocess.PIPE,
                                     env=env, cwd=cwd, bufsize=0)
        with _live_lock:
            _live.add(self)
        self._out = _Stream(self.proc.stdout, stdout_path, self._changed)
        self._err = _Stream(self.proc.stderr, stderr_path, self._changed)
        self._writer = None
        if stdin_text is not None:
            self._writer = threading.Thread(target=self._write, args=(stdin_text,), daemon=True)
            self._writer.start()

    def _write(self, text):
        try:
            self.proc.stdin.write(text.encode())
        except (OSError, ValueError):
            pass  # the child exited or closed its stdin: it reads no more
        finally:
            try:
                self.proc.stdin.close()
            except OSError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop(signal.SIGKILL)
        return False

    @property
    def pid(self):
        return self.proc.pid

    def poll(self):
        """The exit status, or None while it runs (a negative status: killed by that signal)."""
        return self.proc.poll()

    def _stream(self, stream):
        if stream not in ("stdout", "stderr"):
            raise ValueError("stream must be 'stdout' or 'stderr', not %r" % (stream,))
        return self._out if stream == "stdout" else self._err

    def lines(self, stream="stdout"):
        """The complete lines read so far (all of them once the child is waited for)."""
        with self._changed:
            return list(self._stream(stream).lines)

    def text(self, stream="stdout"):
        """The text read so far, as the child wrote it."""
        with self._changed:
            return self._stream(stream).text()

    def wait_line(self, pattern=None, timeout=10.0, stream="stdout"):
        """The first line of `stream` (from its start) matching the regex `pattern` (None:
        any line), or None when there is none within `timeout` s or the stream ended
        without one."""
        regex = re.compile(pattern) if pattern is not None else None
        s = self._stream(stream)
        deadline = time.monotonic() + timeout
        seen = 0
        with self._changed:
            while True:
                for line in s.lines[seen:]:
                    if regex is None or regex.search(line):
                        return line
                seen = len(s.lines)
                left = deadline - time.monotonic()
                if s.eof or left <= 0:
                    return None
                self._changed.wait(left)

    def wait(self, timeout):
        """Waits up to `timeout` s for the exit; returns the status (both streams then
        read to their end), or None while it still runs."""
        try:
            status = _wait_exit(self.proc, timeout)
        except subprocess.TimeoutExpired:
            return None
        self._join_readers()
        return status

    def send(self, sig):
        """Sends `sig` if the child still runs (never to a reaped pid: it may be reused)."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)

    def stop(self, sig=signal.SIGTERM, timeout=10.0):
        """Sends `sig` if it runs, waits up to `timeout` s, then SIGKILL; always reaps it and
        ends the readers. Returns the exit status. Calling it again returns the same."""
        if self.proc.poll() is None:
            try:
                self.proc.send_signal(sig)
                _wait_exit(self.proc, timeout)
            except subprocess.TimeoutExpired:
                pass
            finally:
                if self.proc.poll() is None:
                    self.proc.kill()
                    self.proc.wait()
        self._join_readers()
        if not self._stopped:
            self._stopped = True
            with _live_lock:
                _live.discard(self)
        return self.proc.returncode

    def _join_readers(self):
        for s in (self._out, self._err):
            s.thread.join(READER_JOIN_S)
        if self._writer is not None:
            self._writer.join(READER_JOIN_S)


class Completed:
    """What run() returns: the exit status (None if it was killed at its time bound),
    the whole stdout and stderr, and whether the bound was reached."""

    def __init__(self, args, returncode, stdout, stderr, timed_out):
        self.args, self.returncode = args, returncode
        self.stdout, self.stderr, self.timed_out = stdout, stderr, timed_out

    def __repr__(self):
        return "Completed(%r, returncode=%r, timed_out=%r)" % (self.args, self.returncode,
                                                               self.timed_out)


def run(args, timeout, stdin_text=None, env=None, cwd=None):
    """Runs a program to its end, at most `timeout` s (then SIGKILL); returns a Completed
    with everything it printed, also when it was killed."""
    p = Process(args, stdin_text=stdin_text, env=env, cwd=cwd)
    status = p.wait(timeout)
    timed_out = status is None
    status = p.stop(signal.SIGKILL)
    return Completed(p.args, None if timed_out else status, p.text("stdout"), p.text("stderr"),
                     timed_out)


@atexit.register
def _reap_all():
    """No child outlives the script: whatever is still running is killed and reaped."""
    with _live_lock:
        left = list(_live)
    for p in left:
        p.stop(signal.SIGKILL)
