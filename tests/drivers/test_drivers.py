#!/usr/bin/env python3
"""The scale-out drivers against real daemons (docs/scale-out.md): a Dask LocalCluster, a Dask
scheduler and workers started as commands, and GNU parallel, each over a manifest that `sandref
suite plan` wrote for tests/drivers/data/suite.json, compared with `sandref suite run` of the same
suite by the pixel hashes of every task's images. Every daemon listens on 127.0.0.1 only; the
test starts and stops each by PID and fails when any process it started outlives it.

Usage: test_drivers.py SCENARIO SANDREF SOURCE_DIR  (scenarios: see SCENARIOS at the end)
One line per check; exit 0 when all pass, 1 when one fails, 77 (skipped) without dask.distributed.
"""
import json
import os
import shutil
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import (
    check,
    descendants,
    loopback,
    main,
    manifest_lines,
    marker_hashes,
    markers,  # noqa: E402
    read_json,
    sockets_of,
    temporaries,
)

SUITE = "tests/drivers/data/suite.json"
SPLIT = "tests/drivers/data/split.json"
SLOW = "tests/drivers/data/slow.json"


def driver(source):
    return [sys.executable, os.path.join(source, "tools", "suite-dask")]


def dask_command(source, out, sandref, *options):
    """suite-dask over the manifest that `suite plan` wrote in `out`, with more options."""
    return driver(source) + [
        "--manifest",
        os.path.join(out, "manifest.jsonl"),
        "--sandref",
        sandref,
    ] + list(options)


def plan(run, sandref, suite, out, cache):
    rc, _, err = run.run([sandref, "suite", "plan", suite, "--out", out, "--cache", cache])
    check(rc == 0, "suite plan %s exits 0 (%s)" % (os.path.basename(suite), err.strip()[-200:]))
    return manifest_lines(out)


def baseline(run, sandref, suite, name="local", expect=0):
    """`suite run --jobs 2` of the suite in its own output folder and cache: the hashes every
    driver's run must reproduce. `expect`: its exit status (1 for the slow suite, whose cheap test
    image fails by design)."""
    out, cache = os.path.join(run.tmp, name), os.path.join(run.tmp, name + "-cache")
    rc, _, err = run.run(
        [sandref, "suite", "run", suite, "--out", out, "--cache", cache, "--jobs", "2"], timeout=300
    )
    check(
        rc == expect,
        "suite run --jobs 2 of %s exits %d (exit %d%s)"
        % (
            os.path.basename(suite),
            expect,
            rc,
            (": " + err.strip()[-200:]) if rc != expect else "",
        ),
    )
    return out, marker_hashes(out)


def merged_hashes(out):
    """{case id: (reference hash, test hash, verdict)} from results.json."""
    res = read_json(os.path.join(out, "results.json"))
    return {
        c["id"]: (
            c.get("hashes", {}).get("reference"),
            c.get("hashes", {}).get("test"),
            c["status"],
        )
        for c in res["cases"]
    }


def same_hashes(a, b, what):
    check(sorted(a) == sorted(b), "%s: the same %d ids" % (what, len(a)))
    differ = [i for i in a if a[i] != b.get(i)]
    check(not differ, "%s: every hash equal (differ: %s)" % (what, ", ".join(differ) or "none"))


def wait_for(cond, seconds, what):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        got = cond()
        if got:
            return got
        time.sleep(0.1)
    check(False, "%s within %d s" % (what, seconds))


def starts(out, index):
    """The "start" lines the driver wrote for a task's attempts so far."""
    path = os.path.join(out, "dask", "%d.jsonl" % index)
    try:
        with open(path, encoding="utf-8") as f:
            return [r for r in map(json.loads, f) if r["event"] == "start"]
    except FileNotFoundError:
        return []


def two_workers(run, sandref, source):
    """A LocalCluster of 2 worker processes runs the suite: both ran tasks, every marker was
    written by the task process of the worker dask.json names, the hashes equal `suite run`'s,
    and everything it listened on was 127.0.0.1."""
    suite = os.path.join(source, SUITE)
    local, expected = baseline(run, sandref, suite)
    out, cache = os.path.join(run.tmp, "dask"), os.path.join(run.tmp, "dask-cache")
    lines = plan(run, sandref, suite, out, cache)
    check(
        sum(1 for t in lines if t["kind"] == "region") == 2,
        "the split case is planned as 2 region tasks",
    )
    p = run.start(
        dask_command(source, out, sandref, "--workers", "2"),
        "suite-dask.log",
    )
    # While the first task runs, the sockets of the driver's process tree (scheduler, nannies,
    # workers): every listening one on 127.0.0.1, every connection to 127.0.0.1.
    wait_for(lambda: starts(out, 0), 60, "the first task started")
    socks = sockets_of(descendants(p.pid))
    listening = [s for s in socks if s[0] == "LISTEN"]
    check(len(listening) >= 3, "the scheduler and 2 workers listen (%d sockets)" % len(listening))
    check(
        all(loopback(s[1]) for s in socks)
        and all(loopback(s[3]) for s in socks if s[0] != "LISTEN"),
        "every socket of the cluster is on 127.0.0.1 (%s)"
        % sorted({"%s:%d" % (s[1], s[2]) for s in listening}),
    )
    rc = p.wait(240)
    check(rc == 0, "suite-dask exits 0 like suite run (exit %d)" % rc)
    d = read_json(os.path.join(out, "dask.json"))
    check(
        d["local_cluster"] and d["workers"] == 2 and d["scheduler"].startswith("tcp://127.0.0.1:"),
        "dask.json: a LocalCluster of 2 workers at %s" % d["scheduler"],
    )
    tasks = d["tasks"]
    check(
        [t["index"] for t in tasks] == list(range(len(lines)))
        and all(t["status"] == "done" for t in tasks),
        "dask.json: all %d tasks done" % len(lines),
    )
    check(
        all(t["attempts"] == 1 and t["exit"] == 0 for t in tasks),
        "dask.json: one attempt each, exit 0",
    )
    worker_pids = {t["pid"] for t in tasks}
    check(len(worker_pids) == 2, "dask.json: 2 worker PIDs ran tasks (%s)" % sorted(worker_pids))
    check(p.pid not in worker_pids, "the workers are not the driver's process")
    check(
        all(t["worker"].startswith("tcp://127.0.0.1:") for t in tasks),
        "dask.json: every worker on 127.0.0.1",
    )
    m = markers(out)
    check(len(m) == len(lines), "a done-marker per task (%d)" % len(m))
    by_id = {t["id"]: t for t in tasks}
    check(
        all(m[i]["pid"] == by_id[i]["task_pid"] and m[i]["host"] == by_id[i]["host"] for i in m),
        "each marker's pid and host are those of the task process dask.json names",
    )
    hosts_pids = {(m[i]["host"], by_id[i]["pid"]) for i in m}
    check(len(hosts_pids) == 2, "markers: written below 2 distinct worker processes")
    same_hashes(marker_hashes(out), expected, "markers against suite run")
    # The images themselves, hashed again: each case's reference in the cache (a split one as
    # merge assembled it) and its test image.
    cases = read_json(os.path.join(out, "results.json"))["cases"]
    files = [os.path.join(cache, "refs", c["cacheKey"] + ".exr") for c in cases] + [
        c["test_image"] for c in cases
    ]
    h = suite_hash(run, sandref, *files)
    check(
        h == [c["hashes"]["reference"] for c in cases] + [c["hashes"]["test"] for c in cases],
        "suite hash of the %d references and %d test images gives results.json's hashes"
        % (len(cases), len(cases)),
    )
    same_hashes(merged_hashes(out), merged_hashes(local), "results against suite run")
    check(not temporaries(out, cache), "no temporary file left in the output folder or the cache")


def suite_hash(run, sandref, *files):
    rc, text, err = run.run([sandref, "suite", "hash"] + list(files))
    check(rc == 0, "suite hash of %d file(s) exits 0 (%s)" % (len(files), err.strip()[-200:]))
    return [line.split()[0] for line in text.strip().split("\n")]


def regions(run, sandref, source):
    """A case split into 3 regions: Dask renders the regions on 2 workers, merge assembles the
    frame; its pixels (`sandref suite hash`) equal those of the same frame rendered whole by
    `sandref render`, and results.json reports that hash."""
    split = os.path.join(source, SPLIT)
    out, cache = os.path.join(run.tmp, "dask"), os.path.join(run.tmp, "dask-cache")
    lines = plan(run, sandref, split, out, cache)
    regs = [t for t in lines if t["kind"] == "region"]
    check(len(regs) == 3, "the split case is planned as 3 region tasks (%d)" % len(regs))
    rc, _, err = run.run(
        dask_command(source, out, sandref, "--workers", "2", "--quiet"),
        timeout=240,
    )
    check(
        rc == 1,
        "suite-dask exits 1: the cheap test image fails, by design (exit %d: %s)"
        % (rc, err.strip()[-300:]),
    )
    d = read_json(os.path.join(out, "dask.json"))
    check(
        len({t["pid"] for t in d["tasks"] if t["kind"] == "region"}) == 2,
        "both workers rendered regions",
    )
    case = markers(out)["dunes-split"]
    merged = os.path.join(cache, "refs", case["cacheKey"] + ".exr")
    whole = os.path.join(run.tmp, "whole.exr")
    rc, _, err = run.run(
        [sandref, "render", case["scene"]] + case["args"] + ["-o", whole, "-q"], timeout=240
    )
    check(rc == 0, "sandref render of the whole frame exits 0 (%s)" % err.strip()[-200:])
    h_merged, h_whole = suite_hash(run, sandref, merged, whole)
    check(
        h_merged == h_whole,
        "merged regions and the whole frame: the same pixel hash (%s, %s)" % (h_merged, h_whole),
    )
    got = merged_hashes(out)["dunes-split"]
    check(got[0] == h_whole, "results.json reports that hash for the case's reference")


def killed_worker(run, sandref, source):
    """SIGKILL to the worker that runs the slow task, while it renders: Dask runs the task again
    on the other worker, the task process of the killed worker dies with it, no temporary file is
    left, and the hashes equal those of an undisturbed run."""
    slow = os.path.join(source, SLOW)
    out, cache = os.path.join(run.tmp, "dask"), os.path.join(run.tmp, "dask-cache")
    lines = plan(run, sandref, slow, out, cache)
    check(len(lines) == 1 and lines[0]["kind"] == "case", "one case task planned")
    p = run.start(
        dask_command(source, out, sandref, "--workers", "2", "--retries", "0"),
        "suite-dask.log",
    )
    first = wait_for(lambda: starts(out, 0), 90, "the task started")[0]
    victim = first["pid"]
    children = wait_for(
        lambda: [c for c in descendants(victim) if c != victim],
        10,
        "the worker %d runs the task in a child process" % victim,
    )
    check(
        not os.path.exists(os.path.join(out, "tasks", "0.json")),
        "the task has not finished when its worker dies",
    )
    os.kill(victim, signal.SIGKILL)
    rc = p.wait(240)
    check(
        rc == 1,
        "suite-dask exits 1 after the kill: the cheap test image fails, by design (exit %d)" % rc,
    )
    d = read_json(os.path.join(out, "dask.json"))
    t = d["tasks"][0]
    check(
        t["status"] == "done" and t["attempts"] == 2,
        "the killed task ran twice (%d attempts)" % t["attempts"],
    )
    check(t["pid"] != victim, "its second attempt ran on another worker process (%d)" % t["pid"])
    check(
        markers(out)["dunes-slow"]["pid"] == t["task_pid"] and t["task_pid"] not in children,
        "the marker is the second attempt's",
    )
    check(
        all(
            not os.path.exists("/proc/%d" % c) or open("/proc/%d/stat" % c).read().split()[2] == "Z"
            for c in children
        ),
        "the killed worker's task process died with it",
    )
    check(not temporaries(out, cache), "no temporary file left in the output folder or the cache")
    undisturbed, _ = baseline(run, sandref, slow, "undisturbed", expect=1)
    same_hashes(
        merged_hashes(out), merged_hashes(undisturbed), "results against an undisturbed run"
    )
    same_hashes(
        marker_hashes(out), marker_hashes(undisturbed), "markers against an undisturbed run"
    )


def failing_task(run, sandref, source):
    """The split case's scene is deleted after planning: each region task fails on every
    attempt, Dask gives up after its retries, and merge refuses the frame (exit 2)."""
    # split.json with its scene copied into the test's folder, where it can be deleted.
    suite = read_json(os.path.join(source, SPLIT))
    suite["scenes"] = run.tmp
    suite["cases"][0]["scene"] = "doomed"
    shutil.copy(os.path.join(source, "scenes", "dunes.json"), os.path.join(run.tmp, "doomed.json"))
    split = os.path.join(run.tmp, "split-doomed.json")
    with open(split, "w", encoding="utf-8") as f:
        json.dump(suite, f)
    out, cache = os.path.join(run.tmp, "dask"), os.path.join(run.tmp, "dask-cache")
    lines = plan(run, sandref, split, out, cache)
    regions_ = [t["index"] for t in lines if t["kind"] == "region"]
    check(len(regions_) == 3, "3 region tasks planned")
    os.remove(os.path.join(run.tmp, "doomed.json"))
    rc, _, err = run.run(
        dask_command(source, out, sandref, "--workers", "2", "--retries", "2", "--quiet"),
        timeout=240,
    )
    check(rc == 2, "suite-dask exits 2 (exit %d)" % rc)
    d = read_json(os.path.join(out, "dask.json"))
    for i in regions_:
        t = d["tasks"][i]
        check(
            t["status"] == "failed" and t["attempts"] == 3 and t["exit"] == 2,
            "region task %d: failed after 3 attempts (retries 2), exit 2 (%s, %s, %s)"
            % (i, t["status"], t["attempts"], t["exit"]),
        )
        check(
            "doomed.json" in t.get("error", ""),
            "region task %d failed for the deleted scene (%s)"
            % (i, t.get("error", "").strip()[-160:]),
        )
        check(
            not os.path.exists(os.path.join(out, "tasks", "%d.json" % i)),
            "region task %d left no marker" % i,
        )
    check(d["merge_exit"] == 2, "suite merge refused the frame (exit %s)" % d["merge_exit"])
    res = read_json(os.path.join(out, "results.json"))
    missing = sorted(m["index"] for m in res["missing_markers"])
    check(missing == regions_, "results.json names the regions without a marker (%s)" % missing)
    case = [c for c in res["cases"] if c["id"] == suite["cases"][0]["id"]]
    check(
        len(case) == 1
        and case[0]["status"] == "ERROR"
        and not case[0].get("hashes", {}).get("reference"),
        "the case is an ERROR without a reference hash",
    )
    check(not temporaries(out, cache), "no temporary file left in the output folder or the cache")


def parallel(run, sandref, source):
    """GNU parallel runs every line of the manifest (docs/scale-out.md's one-liner), then merge:
    the same hashes as `suite run`."""
    suite = os.path.join(source, SUITE)
    local, expected = baseline(run, sandref, suite)
    out, cache = os.path.join(run.tmp, "par"), os.path.join(run.tmp, "par-cache")
    lines = plan(run, sandref, suite, out, cache)
    m = os.path.join(out, "manifest.jsonl")
    rc, _, err = run.run(
        [
            "parallel",
            "--will-cite",
            "--jobs",
            "2",
            "--retries",
            "2",
            "--joblog",
            os.path.join(out, "parallel.log"),
            sandref,
            "suite",
            "task",
            "--manifest",
            m,
            "--index",
            "{}",
            ":::",
        ]
        + [str(i) for i in range(len(lines))],
        timeout=240,
    )
    check(rc == 0, "parallel exits 0 (%s)" % err.strip()[-200:])
    rc, _, err = run.run([sandref, "suite", "merge", "--out", out])
    check(rc == 0, "suite merge exits 0 (%s)" % err.strip()[-200:])
    same_hashes(marker_hashes(out), expected, "markers against suite run")
    # tools/suite-compare (what tools/check-slurm judges by) agrees, and sees one changed hash.
    compare = [sys.executable, os.path.join(source, "tools", "suite-compare")]
    rc, text, _ = run.run(compare + [out, local])
    check(
        rc == 0 and "%d tasks agree" % len(lines) in text,
        "suite-compare: the runs agree (%s)" % text.strip(),
    )
    first_case = next(t["index"] for t in lines if t["kind"] == "case")
    marker = os.path.join(local, "tasks", "%d.json" % first_case)
    m = read_json(marker)
    m["hashes"]["test"] = "0" * 32
    with open(marker, "w", encoding="utf-8") as f:
        json.dump(m, f)
    rc, text, _ = run.run(compare + [out, local])
    check(
        rc == 1 and ("task %s:" % m["id"]) in text,
        "suite-compare: exit 1 naming the changed task (%s)" % text.strip().split("\n")[0],
    )


def scheduler(run, sandref, source):
    """`dask scheduler` and two `dask worker` processes, started as a cluster's admin would
    (docs/scale-out.md) but on 127.0.0.1; suite-dask --scheduler runs the suite on them."""
    suite = os.path.join(source, SUITE)
    _, expected = baseline(run, sandref, suite)
    sched_file = os.path.join(run.tmp, "scheduler.json")
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    sched = run.start(
        dask
        + [
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--dashboard-address",
            "127.0.0.1:0",
            "--scheduler-file",
            sched_file,
        ],
        "scheduler.log",
    )
    wait_for(lambda: os.path.exists(sched_file), 60, "the scheduler wrote its address")
    address = read_json(sched_file)["address"]
    check(address.startswith("tcp://127.0.0.1:"), "the scheduler listens on %s" % address)
    workers = [
        run.start(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                address,
                "--nthreads",
                "1",
                "--host",
                "127.0.0.1",
                "--dashboard-address",
                "127.0.0.1:0",
                "--no-nanny",
            ],
            "worker-%d.log" % i,
        )
        for i in range(2)
    ]
    out, cache = os.path.join(run.tmp, "dask"), os.path.join(run.tmp, "dask-cache")
    plan(run, sandref, suite, out, cache)
    rc, _, err = run.run(
        dask_command(
            source, out, sandref, "--scheduler", address, "--wait-workers", "2", "--quiet"
        ),
        timeout=240,
    )
    check(rc == 0, "suite-dask --scheduler exits 0 (%s)" % err.strip()[-300:])
    d = read_json(os.path.join(out, "dask.json"))
    pids = {t["pid"] for t in d["tasks"]}
    check(
        pids <= {w.pid for w in workers} and len(pids) == 2,
        "both dask worker processes ran tasks (%s)" % pids,
    )
    socks = sockets_of([sched.pid] + [w.pid for w in workers])
    check(
        sum(1 for s in socks if s[0] == "LISTEN") >= 3 and all(loopback(s[1]) for s in socks),
        "the scheduler and both workers listen, on 127.0.0.1 only (%d sockets)" % len(socks),
    )
    same_hashes(marker_hashes(out), expected, "markers against suite run")


def bad_manifest(run, sandref, source):
    """A malformed manifest: one line naming the file and line, exit 2, no cluster started and
    nothing written."""
    out = os.path.join(run.tmp, "bad")
    os.makedirs(out)
    m = os.path.join(out, "manifest.jsonl")
    cases = [
        (
            '{"index": 0, "id": "a", "kind": "case"}\n{"index": 1, "id": "b", "kind": "case"\n',
            ":2: not a JSON object",
        ),
        (
            '{"index": 0, "id": "a", "kind": "case"}\n{"index": 5, "id": "b", "kind": "case"}\n',
            ":2: index: 5",
        ),
        ('{"index": 0, "id": "a", "kind": "frame"}\n', ':1: kind: "frame"'),
        (
            '{"index": 0, "id": "a", "kind": "case"}\n{"index": 1, "id": "a", "kind": "case"}\n',
            ':2: id: "a"',
        ),
        ("[1, 2]\n", ":1: not a JSON object"),
    ]
    for text, want in cases:
        with open(m, "w") as f:
            f.write(text)
        rc, out_, err = run.run(driver(source) + ["--manifest", m, "--sandref", sandref])
        lines = err.strip().split("\n")
        check(
            rc == 2 and len(lines) == 1 and (m + want) in lines[0],
            "exit 2 and one line '%s'" % lines[0],
        )
        check(sorted(os.listdir(out)) == ["manifest.jsonl"], "nothing written beside the manifest")
    rc, _, err = run.run(
        driver(source) + ["--manifest", os.path.join(out, "none.jsonl"), "--sandref", sandref]
    )
    check(
        rc == 2 and "cannot read the manifest" in err,
        "a missing manifest: exit 2 (%s)" % err.strip(),
    )


SCENARIOS = {
    f.__name__: f
    for f in (two_workers, regions, killed_worker, failing_task, parallel, scheduler, bad_manifest)
}

if __name__ == "__main__":
    sys.exit(main(SCENARIOS, sys.argv))
