#!/usr/bin/env python3
"""Alternating two-foot gaits of the nominal crawler near its operating drive (issue 12).

    /usr/bin/python3 tools/crawler_alternating.py [--gallop build/gallop] [--out results/continuation]
                                                  [--samples 6]

A 2/K alternating gait: foot 0 strikes, the body flies to a strike of foot 1, then back to
foot 0, K drive periods in all. Heave-only and rigid, every flight is a parabola and every
strike Newton's law, so the orbit solves two equations in the two strike phases (the
second method here, closed form apart from a 2-D Newton): with Y_i = -u_i at the strikes,

    v0+ = (Y1 - Y0)/t1 + g t1/2,  v1- = v0+ - g t1,  v1+ = (Y0 - Y1)/t2 + g t2/2,  v2- = v1+ - g t2
    v1+ + u1' = -e (v1- + u1'),   v0+ + u0' = -e (v2- + u0'),   t1 + t2 = 2 pi K / omega.

In table phases beta_i (beta = 0 where foot i pushes down fastest) and s_i = Gamma_i sin beta_i,
the high-bounce estimate of these (Holmes' map per strike, Jacobian [[1, 2], [-c, e - 2c]],
c = (1 + e) s) gives the orbit's trace 1 + e^2 - 2(1 + e)(c0 + c1) + 4 c0 c1: it is stable only
near s_i ~ 1/2 for the foot that strikes near its top, within ~1/s_other, and the phase
condition puts the other foot at s_other ~ sqrt(2 Gamma D), D = Gamma_0 + Gamma_1 - pi K (1-e)/(1+e):
hundreds to thousands near 30 V. For --samples K per e (from the largest K with an orbit down)
and both arms (foot 1 near its top, foot 0 near its top) the script solves the closed form
at s_top in 0.1 .. 1.5 (the voltage then follows), lets `gallop continue --orbit 2/K --guess`
refine the orbit (Newton on the engine's map, its multipliers), checks the impacts alternate
feet 0 and 1, and fits the trace (linear) and the voltage (quadratic: the branch folds) in
s_top: the stable stretch, trace within +/- (1 + e^4), spans dV in volts. `gallop simulate`
released on the orbit at the stretch's middle (trace 0) and 1e-9 V above says whether a
stable 2/K gait is seen. The central case (both feet near their tops, s_other ~ 1, windows as
wide as the single-foot ones) needs the phase condition met to ~1e-4 rad at a K's threshold:
the script lists the K with thresholds in 29-31 V and the best-met condition.

Writes OUT/alternating.csv (one row per sampled branch and arm) and OUT/alternating.json.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gallop_csv as gc  # noqa: E402

G = 9.80665
V_LO, V_HI = 29.0, 31.0
S_GRID = (0.1, 0.3, 0.5, 0.7, 1.0, 1.5)


def run(cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return r


class Crawler:
    def __init__(self, gallop):
        m = json.loads(run([gallop, "modes", "--json"]).stdout)
        self.omega = 2 * math.pi * m["drive_frequency_hz"]
        self.a30 = [f["amplitude_m"] for f in m["feet"]]
        self.psi = [f["phase_rad"] for f in m["feet"]]

    def amps(self, v):
        return [a * v / 30.0 for a in self.a30]

    def gammas(self, v):
        return [a * self.omega ** 2 / G for a in self.amps(v)]

    def residual(self, th0, th1, v, k, e):
        """The closed-form orbit equations (module doc), in units of g / omega."""
        a, om, psi = self.amps(v), self.omega, self.psi
        u = lambda i, th: a[i] * math.sin(th + psi[i])
        ud = lambda i, th: a[i] * om * math.cos(th + psi[i])
        th2 = th0 + 2 * math.pi * k
        y0, y1 = -u(0, th0), -u(1, th1)
        t1, t2 = (th1 - th0) / om, (th2 - th1) / om
        v0p = (y1 - y0) / t1 + G * t1 / 2
        v1m = v0p - G * t1
        v1p = (y0 - y1) / t2 + G * t2 / 2
        v2m = v1p - G * t2
        e1 = v1p + ud(1, th1) + e * (v1m + ud(1, th1))
        e2 = v0p + ud(0, th0) + e * (v2m + ud(0, th0))
        return [e1 * om / G, e2 * om / G], v0p

    def approx(self, v, k, e, arm, s_top):
        """High-bounce estimate: arm 1 puts foot 1 at s_top, arm 0 foot 0; (th0, th1, mismatch)."""
        g = self.gammas(v)
        sk = math.pi * k * (1 - e) / (1 + e)
        near, far = (1, 0) if arm == 1 else (0, 1)
        b_near = math.asin(s_top / g[near])
        c = (sk - g[near] * math.cos(b_near)) / g[far]
        if abs(c) > 1:
            return None
        b = [0.0, 0.0]
        b[near], b[far] = b_near, math.acos(c)
        th0 = (b[0] - self.psi[0] - math.pi) % (2 * math.pi)
        w0 = math.pi * k / 2 + (g[0] * math.cos(b[0]) - g[1] * math.cos(b[1])) / 2
        th1b = b[1] - self.psi[1] - math.pi
        th1 = th1b + 2 * math.pi * round((th0 + 2 * w0 - th1b) / (2 * math.pi))
        return th0, th1, (th1 - th0) - 2 * w0

    def seed(self, v0, k, e, arm, s_top):
        """The closed-form orbit with foot `arm` at s_top: (V, th0, th1, v0+), or None."""
        v = v0
        for _ in range(40):
            a = self.approx(v, k, e, arm, s_top)
            b = self.approx(v + 1e-7, k, e, arm, s_top)
            if a is None or b is None:
                return None
            m = (a[2] + math.pi) % (2 * math.pi) - math.pi
            if abs(m) < 1e-12:
                break
            v -= m / ((b[2] - a[2]) / 1e-7)
        th0, th1, _ = self.approx(v, k, e, arm, s_top)
        x = [th0, th1, v]
        near = 1 if arm == 1 else 0

        def f(x):
            r, _ = self.residual(x[0], x[1], x[2], k, e)
            th = x[near]
            return r + [self.gammas(x[2])[near] * math.sin(th + self.psi[near] + math.pi) - s_top]

        for _ in range(60):
            r = f(x)
            jac = [[0.0] * 3 for _ in range(3)]
            for j, h in enumerate((1e-8, 1e-8, 1e-9)):
                xp = list(x)
                xp[j] += h
                rp = f(xp)
                for i in range(3):
                    jac[i][j] = (rp[i] - r[i]) / h
            dx = solve(jac, [-q for q in r])
            x = [x[i] + dx[i] for i in range(3)]
            if max(abs(dx[0]), abs(dx[1])) < 1e-13 and abs(dx[2]) < 1e-14 * x[2]:
                break
        r, v0p = self.residual(x[0], x[1], x[2], k, e)
        if max(abs(q) for q in r) > 1e-6:
            return None
        return x[2], x[0] % (2 * math.pi), x[1], v0p

    def s_far(self, th0, th1, v, arm):
        g = self.gammas(v)
        far = 0 if arm == 1 else 1
        th = th0 if far == 0 else th1
        return g[far] * math.sin(th + self.psi[far] + math.pi)


def solve(a, b):
    n = len(b)
    m = [a[i][:] + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]
                for j in range(c, n + 1):
                    m[r][j] -= f * m[c][j]
    return [m[i][n] / m[i][i] for i in range(n)]


def lstsq(xs, ys, deg):
    """Least-squares polynomial coefficients (lowest first), centred at xs' mean."""
    x0 = sum(xs) / len(xs)
    a = [[sum((x - x0) ** (i + j) for x in xs) for j in range(deg + 1)] for i in range(deg + 1)]
    b = [sum(y * (x - x0) ** i for x, y in zip(xs, ys)) for i in range(deg + 1)]
    c = solve(a, b)
    return lambda x: sum(c[i] * (x - x0) ** i for i in range(deg + 1)), c, x0


def refine(g, e, k, seed, scratch):
    """gallop's Newton from the closed-form seed: (multipliers, feet of the orbit) or None."""
    v, th0, _, v0p = seed
    out = scratch + ".csv"
    r = run([g, "continue", "--set", f"contact.restitution={e}", "--vary", f"drive.voltage={v!r}:{v + 1e-9!r}",
             "--orbit", f"2/{k}", "--guess", f"0:{th0!r}:{v0p!r}", "--max-steps", "2", "--quiet", "--force",
             "--out", out], check=False)
    if r.returncode != 0:
        return None
    _, rows = gc.read_branch(out)
    os.remove(out)
    first = rows[0]
    return [float(first["mult_re_0"]), float(first["mult_re_1"])], [q["foot"] for q in first["points"]]


def continue_edge(g, e, k, seed, to, scratch):
    """The first special point continuing the 2/K orbit from the seed toward `to`: (V, kind)."""
    v, th0, _, v0p = seed
    out = scratch + ".edge.csv"
    r = run([g, "continue", "--set", f"contact.restitution={e}", "--vary", f"drive.voltage={v!r}:{to!r}", "--orbit",
             f"2/{k}", "--guess", f"0:{th0!r}:{v0p!r}", "--max-steps", "400", "--quiet", "--force", "--json",
             "--out", out], check=False)
    if r.returncode != 0:
        return None, "no start"
    j = json.loads(r.stdout)
    os.remove(out)
    if not j["start"]["stable"]:
        return None, "unstable start"
    first = next((b for b in j["bifurcations"] if b["branch"] == 0), None)
    return (first["value"], first["type"]) if first else (None, "none")


def release(c, e, v, th0, v0p, dphase=1e-3):
    """The state just after foot 0's strike at phase th0, advanced dphase rad in flight."""
    dt = dphase / c.omega
    y = -c.amps(v)[0] * math.sin(th0 + c.psi[0]) + v0p * dt - 0.5 * G * dt * dt
    return y, v0p - G * dt, (th0 + dphase) % (2 * math.pi)


def simulate(g, c, e, v_orbit, seed, v):
    _, th0, _, v0p = seed
    y, yd, ph = release(c, e, v_orbit, th0, v0p)
    j = json.loads(run([g, "simulate", "--set", f"contact.restitution={e}", "--set", f"drive.voltage={v!r}",
                        "--set", f"init.height={y!r}", "--set", f"init.velocity={yd!r}", "--set",
                        f"init.phase={ph!r}", "--json"]).stdout)
    return f"{j['class']} {j['period']}/{j['cycles']}"


def central(c, e):
    """K with a threshold (Gamma_0 + Gamma_1 = pi K (1-e)/(1+e)) in 29-31 V and the phase
    condition of both feet at their tops there, |Q| (rad, mod 2 pi): the best met."""
    g30 = c.gammas(30.0)
    per_volt = (g30[0] + g30[1]) / 30.0
    diff_per_volt = (g30[0] - g30[1]) / 30.0
    r = (1 - e) / (1 + e)
    k_lo, k_hi = math.ceil(per_volt * V_LO / (math.pi * r)), math.floor(per_volt * V_HI / (math.pi * r))
    best = None
    for k in range(k_lo, k_hi + 1):
        vk = math.pi * k * r / per_volt
        q = math.pi * k + diff_per_volt * vk - (c.psi[0] - c.psi[1])
        q = (q + math.pi) % (2 * math.pi) - math.pi
        if best is None or abs(q) < abs(best[2]):
            best = (k, vk, q)
    return {"thresholds_in_range": k_hi - k_lo + 1, "best_K": best[0], "best_threshold_v": best[1],
            "best_phase_condition_rad": best[2]}


def census(c, e, law, d_exact=50.0):
    """All alternating windows in 29-31 V by the high-bounce estimate (module doc): for each K
    and each foot near its top, the voltages where the phase condition holds, V_m in an
    arithmetic progression of step pi / gamma_near (gamma per volt), each a window of width
    law / s_far^2, s_far = Gamma_far sin(beta_far), Gamma_far (1 - cos beta_far) = D; summed
    one by one where D < d_exact and as the integral of that density beyond, up to
    D = Gamma_far (beta_far = pi / 2). Returns the count, the summed width, the share of 2 V and
    the smallest s_far with its K and voltage."""
    g30 = c.gammas(30.0)
    gam = [x / 30.0 for x in g30]  # per volt
    r = (1 - e) / (1 + e)
    dpsi = c.psi[0] - c.psi[1]
    count, total, best = 0.0, 0.0, None
    for near in (0, 1):
        far = 1 - near
        sign = 1.0 if near == 0 else -1.0  # D + Q' (foot 0 near its top) or D - Q' (foot 1)
        step = math.pi / gam[near]
        k_hi = math.floor((gam[0] + gam[1]) * V_HI / (math.pi * r))
        k_lo = max(1, math.ceil(((gam[0] + gam[1]) * V_LO - gam[far] * V_LO) / (math.pi * r)))
        for k in range(k_lo, k_hi + 1):
            sk = math.pi * k * r
            v_k = sk / (gam[0] + gam[1])  # D = 0
            lo, hi = max(V_LO, v_k), min(V_HI, (sk + gam[far] * V_HI) / (gam[0] + gam[1]))
            if hi <= lo:
                continue
            # 2 gamma_near V = S_K - sign (pi K - dpsi) + 2 pi m  (from D +/- Q' = 0)
            base = (sk - sign * (math.pi * k - dpsi)) / (2 * gam[near])
            v_cut = min(hi, (sk + d_exact) / (gam[0] + gam[1]))
            m = math.ceil((lo - base) / step)
            while True:
                v = base + m * step
                if v > v_cut:
                    break
                d = (gam[0] + gam[1]) * v - sk
                g_far = gam[far] * v
                sf = g_far * math.sqrt(max(0.0, 1 - (1 - d / g_far) ** 2))
                count += 1
                total += law / max(sf, 1.0) ** 2
                if best is None or sf < best[0]:
                    best = (sf, k, v, near)
                m += 1
            if hi > v_cut:
                # density 1 / step per volt, width law / s_far^2 ~ law / (2 Gamma_far D) for D << Gamma_far
                a = gam[0] + gam[1]
                lo2 = max(lo, v_cut)
                count += (hi - lo2) / step
                d1, d2 = a * lo2 - sk, a * hi - sk
                total += law / (step * 2 * gam[far] * 30.0 * a) * math.log(d2 / d1)
    return {"windows_in_range": round(count), "summed_width_v": total, "share": total / (V_HI - V_LO),
            "smallest_s_far": best[0], "smallest_s_far_K": best[1], "smallest_s_far_voltage_v": best[2],
            "smallest_s_far_near_foot": best[3], "largest_width_v": law / max(best[0], 1.0) ** 2}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p.add_argument("--gallop", default=os.path.join(root, "build", "gallop"))
    p.add_argument("--out", default=os.path.join(root, "results", "continuation"))
    p.add_argument("--samples", type=int, default=6)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    g = a.gallop
    c = Crawler(g)
    scratch = os.path.join(a.out, "alternating.tmp")
    rows, summary = [], {"voltage_range_v": [V_LO, V_HI], "s_top_grid": list(S_GRID), "restitution": {}}
    for e in (0.3, 0.6, 0.9):
        g30 = c.gammas(30.0)
        r = (1 - e) / (1 + e)
        k_max = math.floor((g30[0] + g30[1]) * (1 + e) / (math.pi * (1 - e)))
        # From the largest K with an orbit near 30 V down to D ~ Gamma_1 / 4.
        span = int(0.25 * g30[1] / (math.pi * r))
        ks = sorted({k_max - round(span * (j / max(a.samples - 1, 1)) ** 2) - 1 for j in range(a.samples)})
        per_e = {"central": central(c, e)}

        def sample(k, v0, arms, tag):
            for arm in arms:
                row = {"restitution": e, "K": k, "near_foot": arm, "sample": tag, "points": 0}
                pts = []
                for s in S_GRID:
                    sd = c.seed(v0, k, e, arm, s)
                    if sd is None:
                        continue
                    ref = refine(g, e, k, sd, scratch)
                    if ref is None or ref[1] != [0, 1]:
                        continue
                    pts.append((s, sd, sum(ref[0]), c.s_far(sd[1], sd[2], sd[0], arm)))
                row["points"] = len(pts)
                if len(pts) >= 4:
                    trace, tc, _ = lstsq([q[0] for q in pts], [q[2] for q in pts], 1)
                    volt, vc, vx0 = lstsq([q[0] for q in pts], [q[1][0] for q in pts], 2)
                    slope = tc[1]
                    s_mid = vx0 - tc[0] / slope  # trace 0
                    lim = 1 + e ** 4
                    s_a, s_b = s_mid - lim / slope, s_mid + lim / slope
                    s_fold = vx0 - vc[1] / (2 * vc[2])
                    row.update({"voltage_v": repr(volt(s_mid)), "s_far": sum(q[3] for q in pts) / len(pts),
                                "trace_slope": slope, "s_stable_from": min(s_a, s_b), "s_stable_to": max(s_a, s_b),
                                "s_fold": s_fold, "trace_at_fold": trace(s_fold), "voltage_curvature": vc[2],
                                "width_v": abs(volt(s_a) - volt(s_b)), "ulp_v": math.ulp(volt(s_mid))})
                    mid = c.seed(v0, k, e, arm, s_mid)
                    if mid is not None and row["width_v"] > 1e-11:
                        # Resolvable: the edges by continuation from the middle, down and up.
                        w = row["width_v"]
                        edges = [continue_edge(g, e, k, mid, mid[0] + d * 3 * w, scratch) for d in (-1, 1)]
                        (lo, lo_kind), (hi, hi_kind) = edges
                        row.update({"lower_v": lo, "lower_kind": lo_kind, "upper_v": hi, "upper_kind": hi_kind})
                        if lo is not None and hi is not None:
                            row["width_continued_v"] = hi - lo
                            # Outside: past the fold, where the branch turns back (no 2/K orbit there).
                            v_out = hi + 3 * (hi - lo) if hi_kind == "fold" else lo - 3 * (hi - lo)
                            row["simulate_inside"] = simulate(g, c, e, mid[0], mid, mid[0])
                            row["simulate_outside"] = simulate(g, c, e, mid[0], mid, v_out)
                            row["confirmed"] = (row["simulate_inside"] == f"periodic 2/{k}" and
                                                row["simulate_outside"] != f"periodic 2/{k}")
                    elif mid is not None:
                        # Below what continuation resolves: simulate in its middle only.
                        row["simulate_inside"] = simulate(g, c, e, mid[0], mid, mid[0])
                rows.append(row)
                print(f"e={e} K={k} near foot {arm}: {row}", file=sys.stderr)

        for k in ks:
            sample(k, 30.0, (1, 0), "near 30 V")
        done = [q for q in rows if q["restitution"] == e and "width_v" in q]
        # width x s_far^2 of the branches resolved (stretch over 10 ulp of the voltage)
        resolved = sorted(q["width_v"] * q["s_far"] ** 2 for q in done if q["width_v"] > 10 * q["ulp_v"])
        per_e["width_law_c_v"] = resolved[len(resolved) // 2] if resolved else None
        if resolved:
            per_e.update(census(c, e, per_e["width_law_c_v"]))
            # The widest window the census predicts, sampled too.
            sample(per_e["smallest_s_far_K"], per_e["smallest_s_far_voltage_v"], (per_e["smallest_s_far_near_foot"],),
                   "widest predicted")
            widest = rows[-1]
            if "width_continued_v" in widest:
                # The law calibrated on the window continuation resolves best, the census again.
                per_e["width_law_fitted_c_v"] = per_e["width_law_c_v"]
                per_e["width_law_c_v"] = widest["width_continued_v"] * widest["s_far"] ** 2
                per_e.update(census(c, e, per_e["width_law_c_v"]))
        done = [q for q in rows if q["restitution"] == e and "width_v" in q]
        per_e["branches_sampled"] = len([q for q in rows if q["restitution"] == e])
        per_e["branches_measured"] = len(done)
        per_e["max_width_v"] = max((q["width_v"] for q in done), default=None)
        per_e["width_times_s_far_squared"] = sorted(q["width_v"] * q["s_far"] ** 2 for q in done)
        per_e["stable_seen_by_simulate"] = sum(1 for q in done if q.get("simulate_inside") == f"periodic 2/{q['K']}")
        cont = [q for q in done if "width_continued_v" in q]
        per_e["windows_continued"] = len(cont)
        per_e["windows_confirmed"] = sum(1 for q in cont if q.get("confirmed"))
        per_e["continued_over_estimated_width"] = [q["width_continued_v"] / q["width_v"] for q in cont]
        summary["restitution"][str(e)] = per_e
    for f in os.listdir(a.out):
        if f.startswith("alternating.tmp"):
            os.remove(os.path.join(a.out, f))
    keys = []
    for q in rows:
        keys += [k for k in q if k not in keys]
    with open(os.path.join(a.out, "alternating.csv"), "w", newline="") as f:
        f.write(f"# gallop crawler alternating gaits (tools/crawler_alternating.py) samples={a.samples}\n")
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "alternating.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
