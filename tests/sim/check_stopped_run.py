"""A stopped lwr_sim run leaves no half-written file (docs/scenarios.md "Outputs").

check_stopped_run.py LWR_SIM SCENARIO.toml WORK_DIR

1. SIGTERM after ~2 s: exit status 143, summary.json parses with "complete": false and
   ticks < the requested ticks, log.csv has exactly ticks + 1 lines, each with every column.
2. SIGKILL after ~2 s: no summary.json (it is written only at the end, atomically, and no
   .tmp is left readable as a summary); every line of log.csv is whole (every column, ends
   in a newline).
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

DURATION_S = 600  # far longer than the test waits: the run is always stopped mid-way


def start(sim, scenario, out):
    return subprocess.Popen([sim, "run", scenario, "--out", out, "--duration", str(DURATION_S)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def wait_for_log(case_dir, proc):
    log = os.path.join(case_dir, "log.csv")
    deadline = time.time() + 60
    while time.time() < deadline:
        if os.path.exists(log) and os.path.getsize(log) > 200_000:
            return log
        if proc.poll() is not None:
            sys.exit("lwr_sim ended before it was stopped: %s" % proc.stderr.read().decode())
        time.sleep(0.05)
    sys.exit("log.csv did not grow within 60 s")


def whole_lines(log):
    with open(log, "rb") as f:
        data = f.read()
    if not data.endswith(b"\n"):
        sys.exit("%s ends inside a line" % log)
    lines = data.decode().splitlines()
    width = len(lines[0].split(","))
    bad = [i for i, line in enumerate(lines) if len(line.split(",")) != width]
    if bad:
        sys.exit("%s: lines %s do not have the header's %d columns" % (log, bad[:5], width))
    return len(lines)


def case_name(scenario):
    return os.path.splitext(os.path.basename(scenario))[0]


def check_sigterm(sim, scenario, work):
    out = os.path.join(work, "term")
    proc = start(sim, scenario, out)
    case_dir = os.path.join(out, case_name(scenario))
    log = wait_for_log(case_dir, proc)
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=60)
    if rc != 128 + signal.SIGTERM:
        sys.exit("SIGTERM: exit status %d, expected %d" % (rc, 128 + signal.SIGTERM))
    with open(os.path.join(case_dir, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("complete") is not False:
        sys.exit("SIGTERM: summary.json is not marked \"complete\": false")
    ticks = int(summary["ticks"])
    if not 0 < ticks < DURATION_S * 1000:
        sys.exit("SIGTERM: summary says %d ticks" % ticks)
    n = whole_lines(log)
    if n != ticks + 1:
        sys.exit("SIGTERM: log.csv has %d lines for %d ticks" % (n, ticks))
    print("SIGTERM: exit %d, summary incomplete after %d ticks, log.csv %d whole lines"
          % (rc, ticks, n))


def check_sigkill(sim, scenario, work):
    out = os.path.join(work, "kill")
    proc = start(sim, scenario, out)
    case_dir = os.path.join(out, case_name(scenario))
    log = wait_for_log(case_dir, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    if os.path.exists(os.path.join(case_dir, "summary.json")):
        sys.exit("SIGKILL: a summary.json exists for a run that never finished")
    n = whole_lines(log)
    print("SIGKILL: no summary.json, log.csv %d whole lines" % n)


def main():
    sim, scenario, work = sys.argv[1:4]
    # A fresh directory: a log left by an earlier run must not be taken for this one's (the
    # log appears only once lwr_sim has installed its signal handlers).
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    check_sigterm(sim, scenario, work)
    check_sigkill(sim, scenario, work)


if __name__ == "__main__":
    main()
