#!/usr/bin/env python3
"""A search for traffic faults that break case C's energy criterion over FRI (docs/fri.md §8).

Random traffic-fault settings first (loss rate, burst period and length, duplication,
reordering, damaged datagrams, seed), then mutations of the worst found. Each candidate runs
case C over FRI in lock-step (lwr_fri_remote + lwr_sim --fri on 127.0.0.1) and is scored
by the criterion's ratio (S - E_lim) / max(1e-4, 1% E_lim): above 1 breaks it. Also reported:
the worst joint-velocity ratio and whether the run completed.

usage: /usr/bin/python3 scripts/fri_fault_search.py BUILD_DIR OUT_DIR [--random N]
       [--mutations M] [--duration S] [--port P] [--seed K] [--family all|loss1|burst50]
       [--command-hold-ticks H] [--candidate JSON]
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys


def run_candidate(build, out, port, duration, c, hold_ticks):
    if os.path.exists(out):
        shutil.rmtree(out)
    os.makedirs(out)
    scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenarios", "C.toml")
    remote = [os.path.join(build, "tools/fri_remote/lwr_fri_remote"), scenario,
              "--listen", "127.0.0.1:%d" % (port + 1), "--krc", "127.0.0.1:%d" % port,
              "--timeout-ms", "20", "--connect-timeout-s", "60"]
    if hold_ticks is not None:
        remote += ["--command-hold-ticks", str(hold_ticks)]
    flags = ["--fri-loss", "%.4f" % c["loss"], "--fri-duplicate", "%.3f" % c["duplicate"],
             "--fri-reorder", "%.3f" % c["reorder"], "--fri-corrupt", "%.3f" % c["corrupt"],
             "--fri-seed", str(c["seed"])]
    if c["burst_period"] > 0:
        flags += ["--fri-burst-period", "%.3f" % c["burst_period"],
                  "--fri-burst-length", "%.3f" % c["burst_length"]]
    sim = [os.path.join(build, "host_sim/lwr_sim"), "run", scenario, "--out", out, "--fri",
           "--fri-local", "127.0.0.1:%d" % port, "--fri-remote", "127.0.0.1:%d" % (port + 1),
           "--duration", str(duration)] + flags
    with open(os.path.join(out, "remote.err"), "w") as err:
        proc = subprocess.Popen(remote, stderr=err)
        try:
            code = subprocess.run(sim, stdout=subprocess.DEVNULL, timeout=1800).returncode
            if code == 0:
                proc.wait(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
    if code != 0:
        return {"score": float("inf"), "error": "lwr_sim exited with %d" % code}
    s = json.load(open(os.path.join(out, "C", "summary.json")))
    lim = max(1e-4, 0.01 * (s["E_lim_at_max_violation_J"] or 0.0))
    return {"score": s["max_energy_violation_J"] / lim, "violation_J": s["max_energy_violation_J"],
            "limit_J": lim, "qd_ratio": s["max_joint_velocity_ratio"],
            "complete": s["complete"], "fault_ticks": s["fault_ticks"]}


def random_candidate(rng, family):
    if family == "loss1":  # the fixed test's condition: 1% loss each way, any seed
        return {"loss": 0.01, "burst_period": 0.0, "burst_length": 0.05, "duplicate": 0.0,
                "reorder": 0.0, "corrupt": 0.0, "seed": rng.randrange(1, 1000000)}
    if family == "burst50":  # 50 ms bursts at any period of at least 1 s, no other loss
        return {"loss": 0.0, "burst_period": rng.uniform(1.0, 5.0), "burst_length": 0.05,
                "duplicate": 0.0, "reorder": 0.0, "corrupt": 0.0,
                "seed": rng.randrange(1, 1000000)}
    return {"loss": rng.choice([0.0, rng.uniform(0, 0.02), rng.uniform(0, 0.08)]),
            "burst_period": rng.choice([0.0, rng.uniform(0.5, 4.0)]),
            "burst_length": rng.uniform(0.002, 0.1),
            "duplicate": rng.choice([0.0, rng.uniform(0, 0.1)]),
            "reorder": rng.choice([0.0, rng.uniform(0, 0.1)]),
            "corrupt": rng.choice([0.0, rng.uniform(0, 0.1)]),
            "seed": rng.randrange(1, 1000000)}


def mutate(rng, c, family):
    m = dict(c)
    if family == "loss1":
        m["seed"] = rng.randrange(1, 1000000)
        return m
    if family == "burst50":
        m["burst_period"] = max(1.0, c["burst_period"] * rng.uniform(0.8, 1.25))
        return m
    key = rng.choice(["loss", "burst_period", "burst_length", "seed", "seed"])
    if key == "seed":
        m["seed"] = rng.randrange(1, 1000000)
    elif key == "loss":
        m["loss"] = min(0.2, max(0.0, c["loss"] * rng.uniform(0.5, 2.0) + rng.uniform(0, 0.005)))
    elif key == "burst_period":
        m["burst_period"] = max(0.2, (c["burst_period"] or 2.0) * rng.uniform(0.5, 1.5))
    else:
        m["burst_length"] = min(0.2, max(0.001, c["burst_length"] * rng.uniform(0.5, 2.0)))
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build")
    ap.add_argument("out")
    ap.add_argument("--random", type=int, default=8)
    ap.add_argument("--mutations", type=int, default=8)
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--port", type=int, default=49970)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--command-hold-ticks", type=int, default=None, choices=[0, 1, 2, 3],
                    help="lost answers in a row the controller allows for (default: "
                         "lwr_fri_remote's)")
    ap.add_argument("--family", choices=["all", "loss1", "burst50"], default="all",
                    help="all: any traffic faults; loss1: 1%% loss, any seed; burst50: 50 ms "
                         "bursts, any period >= 1 s")
    ap.add_argument("--candidate", metavar="JSON",
                    help="run only this candidate, e.g. '{\"loss\": 0.01, \"seed\": 66173}' "
                         "(missing fields: no such fault)")
    a = ap.parse_args()
    if a.candidate:
        c = {"loss": 0.0, "burst_period": 0.0, "burst_length": 0.05, "duplicate": 0.0,
             "reorder": 0.0, "corrupt": 0.0, "seed": 1}
        c.update(json.loads(a.candidate))
        r = run_candidate(a.build, os.path.join(a.out, "run"), a.port, a.duration, c,
                          a.command_hold_ticks)
        print("score %.3f (above 1 breaks the criterion) %s %s" % (r["score"], json.dumps(r),
                                                                  json.dumps(c)))
        return 1 if r["score"] > 1.0 else 0
    rng = random.Random(a.seed)
    results = []
    for i in range(a.random + a.mutations):
        if i < a.random or not results:
            c, how = random_candidate(rng, a.family), "random"
        else:
            worst = max(results, key=lambda r: r[1]["score"])[0]
            c, how = mutate(rng, worst, a.family), "mutation"
        r = run_candidate(a.build, os.path.join(a.out, "run"), a.port, a.duration, c,
                          a.command_hold_ticks)
        results.append((c, r))
        print("%2d %-8s score %.3f %s %s" % (i, how, r["score"], json.dumps(r), json.dumps(c)),
              flush=True)
    worst = max(results, key=lambda r: r[1]["score"])
    print("worst: score %.3f (above 1 breaks the criterion) %s %s" % (
        worst[1]["score"], json.dumps(worst[1]), json.dumps(worst[0])))
    with open(os.path.join(a.out, "search.json"), "w") as f:
        json.dump([{"candidate": c, "result": r} for c, r in results], f, indent=1)
    return 1 if worst[1]["score"] > 1.0 else 0


if __name__ == "__main__":
    sys.exit(main())
