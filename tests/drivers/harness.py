"""What the driver tests share (tests/drivers/test_drivers.py): processes started and ended by
PID, the sockets a process tree listens on, the processes a test left behind, and the hashes of a
suite run.

Every process a test starts carries SANDREF_DRIVER_TEST=<its temporary folder> in its
environment (children inherit it, and Dask's worker processes, orphans included), so that the
teardown can find each one by PID and fail when one outlived the test.
"""
import glob
import json
import os
import signal
import socket
import subprocess
import sys
import time

MARK = "SANDREF_DRIVER_TEST"


class Failed(Exception):
    pass


def check(cond, what):
    """One line per check; a failed check ends the test."""
    print("%s: %s" % ("ok" if cond else "FAIL", what), flush=True)
    if not cond:
        raise Failed(what)


class Run:
    """A test's temporary folder and the processes it started."""

    def __init__(self, tmp):
        self.tmp = tmp
        self.env = dict(os.environ, **{MARK: tmp})
        # Dask's own warnings (a worker restarted, a task retried) are expected here.
        self.env.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
        self.procs = []

    def start(self, argv, log, **kw):
        """A daemon (or a long command) in its own session, its output in `log`."""
        f = open(os.path.join(self.tmp, log), "wb")
        p = subprocess.Popen(
            argv,
            stdin=subprocess.DEVNULL,
            stdout=f,
            stderr=subprocess.STDOUT,
            env=self.env,
            start_new_session=True,
            **kw
        )
        f.close()
        self.procs.append(p)
        return p

    def run(self, argv, timeout=120, **kw):
        """A command to its end: (exit status, stdout, stderr)."""
        p = subprocess.run(
            argv, stdin=subprocess.DEVNULL, capture_output=True, env=self.env, timeout=timeout, **kw
        )
        return (
            p.returncode,
            p.stdout.decode("utf-8", "replace"),
            p.stderr.decode("utf-8", "replace"),
        )

    def stop(self, p):
        """SIGTERM to the process (and its session), SIGKILL after 10 s."""
        if p.poll() is None:
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
                try:
                    p.wait(10)
                    break
                except subprocess.TimeoutExpired:
                    continue

    def teardown(self):
        """Stops what the test started, then any process still marked with this test's folder (a
        worker's orphan); returns the ones that were still alive, as `ps` lines."""
        for p in reversed(self.procs):
            self.stop(p)
        left = []
        deadline = time.monotonic() + 5
        while True:
            left = marked_pids(self.tmp)
            if not left or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        lines = []
        if left:
            ps = subprocess.run(
                ["ps", "-o", "pid,ppid,args", "-p", ",".join(map(str, left))],
                capture_output=True,
                text=True,
            )
            lines = ps.stdout.strip().split("\n")[1:]
            for pid in left:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        return lines


def marked_pids(tmp):
    """PIDs of live processes (zombies excluded) whose environment carries this test's mark."""
    want = ("%s=%s" % (MARK, tmp)).encode()
    pids = []
    for d in glob.glob("/proc/[0-9]*"):
        pid = int(d[6:])
        if pid == os.getpid():
            continue
        try:
            with open(d + "/environ", "rb") as f:
                env = f.read().split(b"\0")
            with open(d + "/stat", "rb") as f:
                state = f.read().rsplit(b")", 1)[1].split()[0]
        except OSError:
            continue
        if want in env and state != b"Z":
            pids.append(pid)
    return pids


def descendants(pid):
    """`pid` and every process below it."""
    children = {}
    for d in glob.glob("/proc/[0-9]*/stat"):
        try:
            with open(d, "rb") as f:
                rest = f.read().rsplit(b")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(rest[1]), []).append(int(d.split("/")[2]))
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo.extend(children.get(p, []))
    return out


def _addr(hexaddr):
    ip, port = hexaddr.split(":")
    raw = bytes.fromhex(ip)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1]), int(port, 16)
    # /proc/net/tcp6 prints each 32-bit word in host (little-endian) order.
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words), int(port, 16)


def sockets_of(pids):
    """The TCP sockets the processes hold: [(state, local ip, local port, remote ip)], state
    "LISTEN" or "OTHER"."""
    inodes = set()
    for pid in pids:
        for fd in glob.glob("/proc/%d/fd/*" % pid):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            with open(table) as f:
                rows = f.read().strip().split("\n")[1:]
        except OSError:
            continue
        for row in rows:
            cols = row.split()
            if cols[9] in inodes:
                (lip, lport), (rip, _) = _addr(cols[1]), _addr(cols[2])
                found.append(("LISTEN" if cols[3] == "0A" else "OTHER", lip, lport, rip))
    return found


def loopback(ip):
    return ip == "127.0.0.1" or ip == "::ffff:127.0.0.1"


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def manifest_lines(out):
    with open(os.path.join(out, "manifest.jsonl"), encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def markers(out):
    """{task id: done-marker} of a run's output folder."""
    found = {}
    for path in glob.glob(os.path.join(out, "tasks", "*.json")):
        m = read_json(path)
        found[m["id"]] = m
    return found


def marker_hashes(out):
    """{task id: (reference hash, test hash)} from the done-markers."""
    return {
        i: (m.get("hashes", {}).get("reference"), m.get("hashes", {}).get("test"))
        for i, m in markers(out).items()
    }


def temporaries(*dirs):
    """OutputSet's hidden temporaries (".name.tmp<PID>-...") left anywhere below `dirs`."""
    left = []
    for d in dirs:
        for root, _, files in os.walk(d):
            left += [os.path.join(root, f) for f in files if f.startswith(".") and ".tmp" in f]
    return left


def main(scenarios, argv):
    """test_drivers.py SCENARIO SANDREF SOURCE_DIR: runs one scenario in a fresh temporary folder;
    exit 0 pass, 1 fail, 77 skipped (dask.distributed not installed for this Python)."""
    import tempfile

    if len(argv) != 4 or argv[1] not in scenarios:
        print("usage: %s {%s} SANDREF SOURCE_DIR" % (argv[0], "|".join(scenarios)), file=sys.stderr)
        return 2
    try:
        import distributed  # noqa: F401
    except ImportError:
        print(
            "SKIP: dask.distributed is not installed for %s (Debian: python3-distributed)"
            % sys.executable
        )
        return 77
    name, sandref, source = argv[1], os.path.abspath(argv[2]), os.path.abspath(argv[3])
    tmp = tempfile.mkdtemp(prefix="sandref-drivers-")
    run = Run(tmp)
    # The suites' test commands run `sandref render`: this build's.
    run.env["PATH"] = os.path.dirname(sandref) + os.pathsep + run.env.get("PATH", "")
    status = 0
    t0 = time.monotonic()
    try:
        scenarios[name](run, sandref, source)
    except Failed:
        status = 1
    except subprocess.TimeoutExpired as e:
        print("FAIL: timed out: %s" % (e.cmd,))
        status = 1
    finally:
        left = run.teardown()
        if left:
            print("FAIL: processes left behind:\n  " + "\n  ".join(left))
            status = 1
        else:
            print("ok: no process of the test left")
        if status == 0:
            import shutil

            shutil.rmtree(tmp, ignore_errors=True)
        else:
            print("kept %s" % tmp)
    print("%s: %s in %.1f s" % (name, "passed" if status == 0 else "FAILED", time.monotonic() - t0))
    return status
