"""Independent estimates of the largest Lyapunov exponent (per impact) of a heave-only
crawler run, from its impact-map section alone (`gallop simulate --section FILE.csv`)
and the feet's motion (`gallop modes --json`). Shares no code with gallop's tangent
model (src/analysis/tangent_map.cpp); standard library only. Prints one JSON object.

Section coordinates (t_k, V_k): impact time and the body's velocity just after it.
Impact k at foot i, next impact k+1 at foot j after a free flight tau:
    G = Y_k + V_k tau - g tau^2/2 + u_j(t_k+1) = 0,   Y_k = -u_i(t_k),
    V_k+1 = -e (V_k - g tau) - (1 + e) u_j'(t_k+1).
With c the approach speed (-gap rate before impact; the section's -velocity) and
r_k = e c_k the struck foot's gap rate after impact k, implicit differentiation gives
    dt1/dt0 = (g tau - r_k)/c_k+1,          dt1/dV0 = tau / c_k+1,
    dV1/dt0 = (e g - (1+e) u_j'') dt1/dt0 - e g,
    dV1/dV0 = -e + (e g - (1+e) u_j'') dt1/dV0,     u_j'' = -A_j w^2 sin(w t_k+1 + psi_j),
(det = e^2 c_k / c_k+1, so the two exponents sum to 2 ln e). "exact" is the growth rate
of the product of these 2x2 matrices (QR / Benettin). "bouncing_ball" is the crude
long-flight estimate: for v >> A w the matrix is ~[[1, 2/g], [(1+e) a, e + 2(1+e) a/g]],
a = -u_j'', whose growth per impact is ~ |2 (1+e) a / g| = 2 (1+e) Gamma_j |sin(phase_j)|;
"bouncing_ball" averages ln of that over the recorded impacts, and "bouncing_ball_uniform"
is ln((1+e) Gamma) for a uniform impact phase (<ln|sin|> = -ln 2), Gamma the feet's mean.

Usage: tools/plot lyapunov-check SECTION.csv MODES.json RESTITUTION
"""
import argparse
import json
import math
import sys

from . import readers as rd

PROG = "tools/plot lyapunov-check"
G = 9.80665


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("section", help="gallop simulate --section CSV of a heave-only run")
    p.add_argument("modes", help="gallop modes --json of the same crawler")
    p.add_argument("restitution", type=float)
    a = p.parse_args(argv)
    sec_path, e = a.section, a.restitution
    try:
        with open(a.modes) as f:
            modes = json.load(f)
    except (OSError, ValueError) as err:
        rd.fail(PROG, f"{a.modes}: cannot read ({err})")
    try:
        _, points = rd.read_section(sec_path)
    except rd.InputError as err:
        rd.fail(PROG, str(err))
    w = 2 * math.pi * modes["drive_frequency_hz"]
    feet = modes["feet"]
    rows = []
    for r in points:
        if r["kind"] != "impact":
            print(f"{sec_path}: a '{r['kind']}' event: only pure-impact heave-only runs are handled", file=sys.stderr)
            return 1
        rows.append((r["cycle"], r["phase"], r["velocity"], r["foot"]))
    if len(rows) < 3:
        print(f"{sec_path}: fewer than 3 impacts", file=sys.stderr)
        return 1
    # Product of the 2x2 Jacobians with re-orthonormalisation (first column only suffices
    # for the largest exponent: track a vector, renormalise each step).
    vec = (1.0 / math.sqrt(2), 1.0 / math.sqrt(2))
    total = 0.0
    crude = 0.0
    n = 0
    for k in range(len(rows) - 1):
        c0, p0, v0, i = rows[k]
        c1, p1, v1, j = rows[k + 1]
        tau = ((c1 - c0) * 2 * math.pi + (p1 - p0)) / w
        ca0, ca1 = -v0, -v1  # approach speeds
        r0 = e * ca0
        fj = feet[j]
        sin_j = math.sin(p1 + fj["phase_rad"])
        upp = -fj["amplitude_m"] * w * w * sin_j
        a = (G * tau - r0) / ca1
        b = tau / ca1
        q = e * G - (1 + e) * upp
        c = q * a - e * G
        d = -e + q * b
        # Balanced coordinates (w t, V / (A w)): J_s = D J D^-1, D = diag(w, 1/(A w)). The
        # growth rate does not depend on the scaling.
        aw2 = feet[0]["amplitude_m"] * w * w
        x, y = vec
        x, y = a * x + b * aw2 * y, c / aw2 * x + d * y
        norm = math.hypot(x, y)
        total += math.log(norm)
        vec = (x / norm, y / norm)
        crude += math.log(abs(2 * (1 + e) * fj["gamma"] * sin_j))
        n += 1
    # Drop nothing: the section starts after the transient, and the vector aligns within a
    # few impacts (the second exponent is ~10 per impact below the first).
    gamma_mean = sum(f["gamma"] for f in feet) / len(feet)
    out = {
        "impacts": n,
        "restitution": e,
        "exact": total / n,
        "bouncing_ball": crude / n,
        "bouncing_ball_uniform": math.log((1 + e) * gamma_mean),
        "sum_of_exponents_expected": 2 * math.log(e),
    }
    print(json.dumps(out, indent=2))
    return 0

