"""Closed-form period-1 orbits of the bouncing ball on a sinusoidal table (model.md s.4)
and their Floquet multipliers: the table-limit rows of results/known_stable_points.csv.

No gallop code is used; only the standard library. Usage:
    tools/plot stable-points [--frequency HZ] E:N:GAMMA ...     (prints CSV rows)
    tools/plot stable-points                                    (the shipped rows)
The comment line of each row names the arguments that regenerate it (with
--frequency 60 for the 60 Hz rows).

Derivation (also in results/known_stable_points.csv). Table s(t) = A sin(w t),
Gamma = A w^2 / g. Section: just after an impact, (t_k, v_k), v_k the ball's absolute
velocity. Flight tau = t_{k+1} - t_k; the next impact solves
    G = s(t_k) + v_k tau - g tau^2 / 2 - s(t_{k+1}) = 0,
and Newton's law gives v_{k+1} = -e (v_k - g tau) + (1 + e) s'(t_{k+1}).
Period-1 orbit, one impact every n drive periods (tau = T = 2 pi n / w): the ball lands
at the phase it left, so v - g T = -v, v = g T / 2 = pi n g / w, and the impact law
gives the table velocity there, s' = v (1 - e)/(1 + e), i.e.
    Gamma cos(phi*) = Gamma_n = n pi (1 - e)/(1 + e).
Implicit differentiation of G at the orbit (G_t1 = -(v + s'), G_t0 = v + s', G_v = T):
    dt1/dt0 = 1,   dt1/dv0 = T / (v + s') = (1 + e) / g,
    dv1/dt0 = (1 + e) s'',   dv1/dv0 = -e + (e g + (1 + e) s'') (1 + e) / g,
with s'' = -g Gamma sin(phi*). Hence
    det J = e^2,   tr J = 1 + e^2 - (1 + e)^2 Gamma sin(phi*),
    mu = (tr +/- sqrt(tr^2 - 4 e^2)) / 2.
The orbit with sin(phi*) > 0 is stable while tr > -(1 + e^2), i.e. up to
    Gamma_n,PD = sqrt(Gamma_n^2 + (2 (1 + e^2)/(1 + e)^2)^2)  (a flip, mu = -1);
at Gamma_n it is born in a fold (mu = +1, sin(phi*) = 0). Multipliers are invariant
under the change of section coordinates (t, v) -> (phase, Y').

Initial state: on the orbit at t = 0 (in flight since the impact at phi* - 2 pi n),
rounded to 6 significant digits, so the run starts a small distance off the orbit.
"""
import argparse
import cmath
import math

from . import readers as rd

PROG = "tools/plot stable-points"

G = 9.80665


def orbit(e, n, gamma, freq):
    w = 2 * math.pi * freq
    gn = n * math.pi * (1 - e) / (1 + e)
    if gamma <= gn:
        raise ValueError(f"Gamma {gamma} <= Gamma_{n} = {gn}: no period-1 orbit")
    gpd = math.sqrt(gn**2 + (2 * (1 + e * e) / (1 + e) ** 2) ** 2)
    if gamma >= gpd:
        raise ValueError(f"Gamma {gamma} >= Gamma_{n},PD = {gpd}: the period-1 orbit is unstable")
    phi = math.acos(gn / gamma)  # the sin > 0 branch
    tr = 1 + e * e - (1 + e) ** 2 * gamma * math.sin(phi)
    d = cmath.sqrt(tr * tr - 4 * e * e)
    mu = [(tr + d) / 2, (tr - d) / 2]
    amp = gamma * G / w**2
    v = math.pi * n * G / w
    tau0 = (2 * math.pi * n - phi) / w  # time from the impact before t = 0 to t = 0
    y0 = amp * math.sin(phi) + v * tau0 - 0.5 * G * tau0**2
    v0 = v - G * tau0
    return dict(gn=gn, gpd=gpd, phi=phi, tr=tr, mu=mu, y0=y0, v0=v0)


def fmt_mu(m):
    if abs(m.imag) < 1e-15:
        return f"{m.real:.12g}"
    return f"{m.real:.12g}:{m.imag:.12g}"


def row(e, n, gamma, freq):
    o = orbit(e, n, gamma, freq)
    keys = (f"model.kind=table table.frequency={freq:g} table.gamma={gamma:g} contact.restitution={e:g} "
            f"init.height={o['y0']:.6g} init.velocity={o['v0']:.6g}")
    mu = " ".join(fmt_mu(m) for m in o["mu"])
    fopt = "" if freq == 30e3 else f"--frequency {freq:g} "
    comment = (f"# closed form (tools/plot stable-points {fopt}{e:g}:{n}:{gamma:g}): e = {e:g}, n = {n}, "
               f"Gamma_n = {o['gn']:.6g} < Gamma = {gamma:g} < Gamma_n,PD = {o['gpd']:.6g}; "
               f"phi* = {o['phi']:.9g} rad, tr J = {o['tr']:.9g}, det J = e^2 = {e*e:g}")
    return comment + "\n" + f"{keys},200,30,periodic,1,{n},{mu},1e-7"


SHIPPED = [
    (0.3, 1, 1.9), (0.3, 2, 3.5), (0.3, 3, 5.15),
    (0.5, 1, 1.3), (0.5, 1, 1.45), (0.5, 2, 2.3), (0.5, 3, 3.25),
    (0.8, 1, 0.8), (0.8, 2, 1.0), (0.8, 3, 1.3),
]
SHIPPED_60HZ = [(0.5, 1, 1.2), (0.3, 1, 2.1)]  # a 60 Hz table; 0.3:1:2.1 just below the flip


def spec(text):
    """E:N:GAMMA -> (e, n, Gamma)."""
    try:
        e, n, g = text.split(":")
        return float(e), int(n), float(g)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text}: expected E:N:GAMMA (e.g. 0.5:1:1.45)")


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frequency", type=float, default=30e3, help="table frequency in Hz (default 30e3)")
    p.add_argument("specs", nargs="*", type=spec, metavar="E:N:GAMMA", help="default: the shipped rows")
    a = p.parse_args(argv)
    try:
        if a.specs:
            for e, n, g in a.specs:
                print(row(e, n, g, a.frequency))
            return 0
        for e, n, g in SHIPPED:
            print(row(e, n, g, 30e3))
        for e, n, g in SHIPPED_60HZ:
            print(row(e, n, g, 60.0))
    except ValueError as err:
        rd.fail(PROG, str(err))
    return 0
