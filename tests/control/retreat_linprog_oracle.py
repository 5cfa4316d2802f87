#!/usr/bin/python3
"""Independent oracle for the controller's retreat (tests/control/test_retreat.cpp).

Reads the LP cases written by control_retreat (LWR_RETREAT_DUMP): per case the retreat
objective row a (= J_C M^-1, the signed energy row), the torque box lb/ub, the 7 joint-limit
rows lbA <= A tau <= ubA, and the controller's retreat torque tau. Solves

    min a tau   s.t.  lb <= tau <= ub,  lbA <= A tau <= ubA

(= max retreat acceleration -n^T a_C, which is -(a tau) plus a constant) with
scipy.optimize.linprog (HiGHS), and requires for every case:
  - tau feasible (1e-6 relative, as the controller's acceptance test),
  - the controller's retreat acceleration c0 - a tau within 1 % of the LP's maximum
    c0 - min(a tau): gap <= 0.01 |max|; where the maximum is itself small against what the
    constraints allow (|max| < 0.1 x the half-range (max - min of a tau)/2), the gap must
    be <= 1e-3 of that half-range instead (1 % of a near-zero number is not meaningful).
Prints the worst gaps. Exit 1 on any failure.

usage: retreat_linprog_oracle.py CASES
"""
import sys

import numpy as np
from scipy.optimize import linprog


def read_cases(path):
    cases, cur = [], None
    with open(path) as fh:
        for line in fh:
            t = line.split()
            if not t:
                continue
            if t[0] == "case":
                cur = {"id": int(t[1])}
                cases.append(cur)
            else:
                cur[t[0]] = np.array([float.fromhex(x) for x in t[1:]])
    for c in cases:
        c["A"] = c["A"].reshape(7, 7)
    return cases


def solve(c, sign):
    A_ub = np.vstack([c["A"], -c["A"]])
    b_ub = np.concatenate([c["ubA"], -c["lbA"]])
    keep = np.isfinite(b_ub)
    res = linprog(sign * c["a"], A_ub=A_ub[keep], b_ub=b_ub[keep],
                  bounds=list(zip(c["lb"], c["ub"])), method="highs")
    return res


def main():
    cases = read_cases(sys.argv[1])
    if len(cases) < 100:
        print(f"only {len(cases)} cases")
        return 1
    fails, worst_rel, worst_id, n_small = 0, 0.0, -1, 0
    for c in cases:
        tau = c["tau"]
        tol = lambda b: 1e-6 * (1.0 + np.abs(b))
        Ax = c["A"] @ tau
        feas = (np.all(tau >= c["lb"] - tol(c["lb"])) and np.all(tau <= c["ub"] + tol(c["ub"]))
                and np.all(Ax >= c["lbA"] - tol(c["lbA"])) and np.all(Ax <= c["ubA"] + tol(c["ubA"])))
        lo, hi = solve(c, 1.0), solve(c, -1.0)
        if lo.status != 0 or hi.status != 0:
            print(f"case {c['id']}: linprog status {lo.status}/{hi.status}: {lo.message}")
            fails += 1
            continue
        z_min, z_max = lo.fun, -hi.fun
        c0 = c["c0"][0]
        acc, acc_max = c0 - c["a"] @ tau, c0 - z_min
        gap = acc_max - acc
        half_range = 0.5 * (z_max - z_min)
        if abs(acc_max) >= 0.1 * half_range:
            rel, ok = gap / abs(acc_max), gap <= 0.01 * abs(acc_max)
        else:
            rel, ok = gap / max(half_range, 1e-300), gap <= 1e-3 * half_range
        if rel > worst_rel:
            worst_rel, worst_id = rel, c["id"]
        n_small += abs(acc_max) < 0.1 * half_range
        if not feas or not ok:
            fails += 1
            print(f"case {c['id']}: feasible {feas}, retreat accel {acc:.9g} m/s^2, LP max "
                  f"{acc_max:.9g}, half-range {half_range:.6g}, gap {gap:.3g}")
    print(f"{len(cases)} retreat cases vs scipy linprog (HiGHS): {fails} failing; worst relative "
          f"gap {100 * worst_rel:.5f} % (case {worst_id}); {n_small} cases with a near-zero maximum")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
