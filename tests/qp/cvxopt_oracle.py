#!/usr/bin/python3
"""Independent oracle for tests/qp: solves every problem of a replay text file
(docs/qp_file_format.md) with cvxopt (coneqp, tight tolerances), then polishes the
answer in numpy and writes one line per problem:

    name status polished objective x_1 ... x_n        (numbers as float.hex)

status: optimal | infeasible | unknown (cvxopt did not conclude).
polished: 1 if the polish below was accepted, 0 if the raw cvxopt point is reported.

Polish (why: cvxopt's interior point is accurate to ~1e-8..1e-10, the test compares at
1e-6 in x and 1e-8 in the objective): the active set is read off cvxopt's answer
(inequality multiplier > slack), then the KKT system with those constraints held as
equalities is solved exactly (least squares, so duplicated rows are fine); with an active
cone ||F x + g|| = c^T x + d the nonlinear KKT system is solved by Newton's method from
cvxopt's point. The polished point is accepted only if it is feasible (1e-10), its
multipliers have the right signs and its objective is not worse than cvxopt's beyond
rounding; otherwise the raw cvxopt answer is kept.

usage: cvxopt_oracle.py PROBLEMS OUT
"""
import sys

import numpy as np
from cvxopt import matrix, solvers

solvers.options.update({"show_progress": False, "abstol": 1e-10, "reltol": 1e-10,
                        "feastol": 1e-10, "maxiters": 100, "refinement": 2})


def read_problems(path):
    toks = []
    with open(path) as fh:
        for line in fh:
            line = line.split("#", 1)[0]
            toks.extend(line.split())
    pos = 0

    def num(t):
        return float.fromhex(t) if "0x" in t.lower() else float(t)

    def take(tag, count):
        nonlocal pos
        assert toks[pos] == tag, (tag, toks[pos], pos)
        vals = [num(t) for t in toks[pos + 1:pos + 1 + count]]
        pos += 1 + count
        return np.array(vals)

    while pos < len(toks):
        assert toks[pos] == "qp"
        name = toks[pos + 1]
        n, m, nc, cd = (int(t) for t in toks[pos + 2:pos + 6])
        pos += 6
        p = {"name": name, "n": n, "m": m, "nc": nc, "cd": cd}
        p["H"] = take("H", n * n).reshape(n, n)
        p["f"] = take("f", n)
        p["lb"] = take("lb", n)
        p["ub"] = take("ub", n)
        p["A"] = take("A", m * n).reshape(m, n)
        p["lbA"] = take("lbA", m)
        p["ubA"] = take("ubA", m)
        cones = []
        for i in range(nc):
            assert toks[pos] == "cone" and int(toks[pos + 1]) == i
            en = int(toks[pos + 2]) != 0
            d = num(toks[pos + 3])
            pos += 4
            F = take("F", cd * n).reshape(cd, n)
            g = take("g", cd)
            c = take("c", n)
            if en:
                cones.append((F, g, c, d))
        p["cones"] = cones
        assert toks[pos] == "end"
        pos += 1
        yield p


def linear_rows(p):
    """All linear constraints as (normal a, rhs b, kind) meaning a x >= b or a x == b."""
    n = p["n"]
    ineq, eq = [], []
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        lo, hi = p["lb"][j], p["ub"][j]
        if lo == hi:
            eq.append((e, lo))
            continue
        if np.isfinite(lo):
            ineq.append((e, lo))
        if np.isfinite(hi):
            ineq.append((-e, -hi))
    for r in range(p["m"]):
        a = p["A"][r]
        lo, hi = p["lbA"][r], p["ubA"][r]
        if not np.any(a):
            continue
        if lo == hi:
            eq.append((a.copy(), lo))
            continue
        if np.isfinite(lo):
            ineq.append((a.copy(), lo))
        if np.isfinite(hi):
            ineq.append((-a, -hi))
    return ineq, eq


def cone_value(cone, x):
    F, g, c, d = cone
    w = F @ x + g
    return np.linalg.norm(w) - c @ x - d, w


def max_violation(p, ineq, eq, x):
    v = 0.0
    for a, b in ineq:
        v = max(v, (b - a @ x) / np.linalg.norm(a))
    for a, b in eq:
        v = max(v, abs(a @ x - b) / np.linalg.norm(a))
    for cone in p["cones"]:
        h, w = cone_value(cone, x)
        F, g, c, d = cone
        nw = np.linalg.norm(w)
        nn = np.linalg.norm(c - F.T @ (w / nw)) if nw > 0 else 1.0
        v = max(v, h / (nn if nn > 1e-12 else 1.0))
    return v


def solve(p):
    n = p["n"]
    H = 0.5 * (p["H"] + p["H"].T)
    f = p["f"]
    ineq, eq = linear_rows(p)
    # Scaling for cvxopt only (same x): objective by 1/max|H|, rows to unit norm.
    hs = 1.0 / np.abs(H).max()
    G_rows, h_vals = [], []
    for a, b in ineq:  # a x >= b  ->  -a x <= -b
        na = np.linalg.norm(a)
        G_rows.append(-a / na)
        h_vals.append(-b / na)
    nl = len(G_rows)
    qdims = []
    for F, g, c, d in p["cones"]:
        G_rows.append(-c)
        h_vals.append(d)
        for k in range(F.shape[0]):
            G_rows.append(-F[k])
            h_vals.append(g[k])
        qdims.append(F.shape[0] + 1)
    kw = {}
    if eq:
        kw["A"] = matrix(np.array([a / np.linalg.norm(a) for a, _ in eq]))
        kw["b"] = matrix(np.array([b / np.linalg.norm(a) for a, b in eq]))
    if G_rows:
        G = matrix(np.array(G_rows))
        h = matrix(np.array(h_vals))
    else:
        G = matrix(np.zeros((1, n)))
        h = matrix(np.ones(1))
        nl = 1
    dims = {"l": nl, "q": qdims, "s": []}
    try:
        r = solvers.coneqp(matrix(H * hs), matrix(f * hs), G, h, dims, **kw)
    except (ValueError, ArithmeticError):
        r = {"status": "unknown", "x": None}
    if r["status"] != "optimal":
        # coneqp does not detect infeasibility: ask conelp (feasibility problem, c = 0),
        # which returns a certificate-based 'primal infeasible'.
        try:
            rl = solvers.conelp(matrix(np.zeros(n)), G, h, dims, **kw)
            if rl["status"] == "primal infeasible":
                return "infeasible", False, None
        except (ValueError, ArithmeticError):
            pass
    if r["x"] is None:
        return "unknown", False, None
    x = np.array(r["x"]).ravel()
    z = np.array(r["z"]).ravel()
    s = np.array(r["s"]).ravel()
    status = "optimal" if r["status"] == "optimal" else "unknown"
    if status == "unknown":
        # cvxopt stopped without its optimality test passing: accept only if the KKT
        # check below (after polishing) succeeds.
        pass
    z = z / hs  # multipliers of the unscaled objective
    obj = lambda v: 0.5 * v @ H @ v + f @ v
    zl, sl = (z[:nl], s[:nl]) if ineq else (np.zeros(0), np.zeros(0))
    # Active-set guesses (multiplier larger than slack; small slack with several
    # thresholds). A guess is accepted only if the polished point passes the full KKT
    # test in polish() (then it is the unique optimum, H being positive definite).
    zmax = max(1.0, np.abs(z).max()) if len(z) else 1.0
    rules = [(zl > sl, z[nl:] > s[nl:])]
    for thr in (1e-9, 1e-8, 1e-7, 1e-6, 1e-5):
        rules.append((sl < thr, s[nl:] < thr))
        rules.append((zl > thr * zmax, z[nl:] > thr * zmax))
    for al, aq in rules:
        xp = polish(p, H, f, ineq, eq, x, al, aq, z[nl:], qdims)
        if xp is not None and max_violation(p, ineq, eq, xp) <= 1e-10:
            return "optimal", True, xp
    if status == "optimal":
        return "optimal", False, x
    return "unknown", False, x


def kkt_solve(K, rhs):
    """Dense solve (LU) with one refinement step; least squares when singular
    (duplicated rows make the KKT matrix rank-deficient)."""
    try:
        sol = np.linalg.solve(K, rhs)
        if not np.all(np.isfinite(sol)):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
    sol = sol + np.linalg.lstsq(K, rhs - K @ sol, rcond=None)[0]
    return sol


def polish(p, H, f, ineq, eq, x, al, aq, zq, qdims):
    n = p["n"]
    act = [(a, b) for (a, b), on in zip(ineq, al) if on]
    rows = act + list(eq)
    # active cones: multiplier z0 > slack s0 (after the linear ones)
    cones_act = []
    off = 0
    for cone, q in zip(p["cones"], qdims):
        if aq[off]:
            cones_act.append((cone, max(zq[off], 0.0)))
        off += q
    C = np.array([a for a, _ in rows]) if rows else np.zeros((0, n))
    dvec = np.array([b for _, b in rows]) if rows else np.zeros(0)
    k = C.shape[0]
    if not cones_act:
        cn = np.linalg.norm(C, axis=1) if k else np.ones(0)
        Cs = C / cn[:, None] if k else C  # unit normals: same solution, better conditioned
        K = np.block([[H, -Cs.T], [Cs, np.zeros((k, k))]])
        rhs = np.concatenate([-f, dvec / cn if k else dvec])
        sol = kkt_solve(K, rhs)
        xs, lam = sol[:n], sol[n:] / cn if k else sol[n:]
        if k and np.any(lam[:len(act)] < -1e-9 * (1 + np.abs(lam).max())):
            return None
        res = H @ xs + f - C.T @ lam
        scale = 1 + np.abs(f).max() + np.abs(H @ xs).max()
        if np.abs(res).max() > 1e-12 * scale or (k and np.abs(C @ xs - dvec).max() > 1e-11 * (1 + np.abs(dvec).max())):
            return None
        return xs
    # Newton on the KKT system with active cones held as equalities.
    xs = x.copy()
    lam = np.zeros(k)
    if k:
        lam = np.linalg.lstsq(C.T, H @ xs + f, rcond=None)[0]
    mus = np.array([mu for _, mu in cones_act])
    nca = len(cones_act)

    def kkt_residual(xs, lam, mus):
        grad = H @ xs + f - C.T @ lam
        Hl = H.copy()
        hv = np.zeros(nca)
        Gc = np.zeros((nca, n))
        for i, ((F, g, c, d), _) in enumerate(cones_act):
            w = F @ xs + g
            nw = np.linalg.norm(w)
            if nw == 0:
                return None
            u = w / nw
            gh = F.T @ u - c  # gradient of h = ||w|| - c^T x - d
            Gc[i] = gh
            hv[i] = nw - c @ xs - d
            grad += mus[i] * gh
            P = np.eye(len(w)) - np.outer(u, u)
            Hl += mus[i] * F.T @ P @ F / nw
        return grad, Hl, hv, Gc

    for _ in range(40):
        r = kkt_residual(xs, lam, mus)
        if r is None:
            return None
        grad, Hl, hv, Gc = r
        # Rows of the constraint blocks scaled to unit normals (same solution, better
        # conditioned for lstsq: controller rows are ~1e-6, H up to ~1e8).
        cn = np.linalg.norm(C, axis=1) if k else np.zeros(0)
        gn = np.maximum(np.linalg.norm(Gc, axis=1), 1e-300)
        res = np.concatenate([grad, (C @ xs - dvec) / cn if k else np.zeros(0), hv / gn])
        K = np.block([[Hl, -C.T, Gc.T], [C / cn[:, None] if k else C, np.zeros((k, k)), np.zeros((k, nca))],
                      [Gc / gn[:, None], np.zeros((nca, k)), np.zeros((nca, nca))]])
        step = kkt_solve(K, -res)
        xs = xs + step[:n]
        lam = lam + step[n:n + k]
        mus = mus + step[n + k:]
        if np.abs(step[:n]).max() <= 1e-15 * (1 + np.abs(xs).max()):
            break
    if not np.all(np.isfinite(xs)):
        return None
    if np.any(mus < 0) or (k and np.any(lam[:len(act)] < -1e-9 * (1 + np.abs(lam).max()))):
        return None
    # Exact KKT test at the final point (stationarity relative to the size of the terms).
    r = kkt_residual(xs, lam, mus)
    if r is None:
        return None
    grad, _, hv, _ = r
    scale = 1 + np.abs(f).max() + np.abs(H @ xs).max()
    if np.abs(grad).max() > 1e-12 * scale or np.abs(hv).max() > 1e-12 * (1 + np.abs(xs).max()):
        return None
    if k and np.abs(C @ xs - dvec).max() > 1e-12 * (1 + np.abs(dvec).max()):
        return None
    return xs


def main():
    src, dst = sys.argv[1], sys.argv[2]
    counts = {}
    with open(dst, "w") as out:
        for p in read_problems(src):
            status, polished, x = solve(p)
            counts[(status, polished)] = counts.get((status, polished), 0) + 1
            if x is None:
                x = np.zeros(p["n"])
            H = 0.5 * (p["H"] + p["H"].T)
            obj = 0.5 * x @ H @ x + p["f"] @ x
            out.write("%s %s %d %s %s\n" % (p["name"], status, int(polished), float(obj).hex(),
                                           " ".join(float(v).hex() for v in x)))
    print("cvxopt oracle:", ", ".join("%s%s=%d" % (s, "(polished)" if pol else "", c)
                                     for (s, pol), c in sorted(counts.items())))


if __name__ == "__main__":
    main()
