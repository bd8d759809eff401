"""Independent 2-D plane-stress finite-element check of the stator's free-free modes.

Shares no code with gallop (src/beam/fe_frame.cpp). The stator (28 x 5 mm in the plane,
b = 10 mm out of plane) and, optionally, the PZT patch (15.45 x 0.5 mm, bonded on top,
centred: x in [6.275, 21.725] mm, same b) are meshed with 9-node Lagrange quadrilaterals
(biquadratic, 3x3 Gauss: no shear locking), consistent mass, sparse assembly, and solved
with scipy.sparse.linalg.eigsh in shift-invert mode about a small positive shift; the
three rigid-body modes are dropped. A mode is "bending" when the stator mid-line (y = 0)
moves mainly transversely (rms u_y > rms u_x along it), "axial" otherwise.

First the element is validated on a slender free-free bar (L/h = 50): bending against
Euler-Bernoulli (beta_n L = 4.73004, 7.85320, 10.99561) and against the exact Timoshenko
free-free solution (transfer matrix, kappa = 10(1+nu)/(12+11nu)), axial against c/2L.

Usage: tools/plot check-plane-stress [--quick | --fine]    (numpy and scipy)
       (--quick: coarse 28x5 mesh only and a coarser validation bar, ~2 s;
        default: meshes 28x5, 56x10, 112x20, ~15 s; --fine adds 224x40, ~30 s more)
"""
import argparse
import math
import time

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.sparse as sp
import scipy.sparse.linalg as spla

# Nominal design (docs/model.md, sections 1-2), SI units.
L, B, H = 28e-3, 10e-3, 5e-3
E, RHO, NU = 170e9, 7850.0, 0.3
LP, HP, EP, RHOP, NUP = 15.45e-3, 0.5e-3, 61e9, 7700.0, 0.3  # patch nu: the frame's choice (stator nu)
X1, X2 = 0.5 * (L - LP), 0.5 * (L + LP)

FRAME = [(28.441, "bending"), (66.627, "bending"), (83.399, "axial"), (111.614, "bending"),
         (158.905, "bending"), (163.852, "axial"), (206.076, "bending")]  # gallop, fe, 224 el., patch
FRAME_BARE = [27.607, 66.119, 83.100, 112.001, 160.258, 166.200, 208.753]  # same, patch 1e-9 m thin
THESIS = [29.11, 67.56, 85.68, 110.68, 154.99, 170.97, 192.54]  # Paper II, Table 2 (2-D, with feet)

# ---------------------------------------------------------------- element (Q9, 3x3 Gauss)
_G, _W = np.polynomial.legendre.leggauss(3)


def _lag(s):
    """Quadratic Lagrange shape functions at nodes -1, 0, 1 and their derivatives."""
    return (np.array([0.5 * s * (s - 1), 1 - s * s, 0.5 * s * (s + 1)]),
            np.array([s - 0.5, -2 * s, s + 0.5]))


def dmatrix(youngs, nu, plane_strain):
    if plane_strain:
        c = youngs / ((1 + nu) * (1 - 2 * nu))
        return c * np.array([[1 - nu, nu, 0], [nu, 1 - nu, 0], [0, 0, 0.5 - nu]])
    c = youngs / (1 - nu * nu)
    return c * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, 0.5 * (1 - nu)]])


def q9_matrices(dx, dy, dmat, rho, thick):
    """Stiffness and consistent mass (18x18) of a dx x dy rectangle; local node k = 3 j + i
    (i along x, j along y, each -1, 0, 1); dof 2k = u_x, 2k+1 = u_y."""
    ke = np.zeros((18, 18))
    me = np.zeros((18, 18))
    detj = dx * dy / 4
    for a, wa in zip(_G, _W):
        nx, dnx = _lag(a)
        for c, wc in zip(_G, _W):
            ny, dny = _lag(c)
            n = np.outer(ny, nx).ravel()              # index j*3+i
            nxd = np.outer(ny, dnx).ravel() * (2 / dx)
            nyd = np.outer(dny, nx).ravel() * (2 / dy)
            bm = np.zeros((3, 18))
            bm[0, 0::2] = nxd
            bm[1, 1::2] = nyd
            bm[2, 0::2] = nyd
            bm[2, 1::2] = nxd
            w = wa * wc * detj * thick
            ke += w * bm.T @ dmat @ bm
            nn = np.outer(n, n) * (w * rho)
            me[0::2, 0::2] += nn
            me[1::2, 1::2] += nn
    return ke, me


# ---------------------------------------------------------------- mesh and assembly
def split(cuts, target):
    """Element edges: `target` elements over the segments between `cuts`, by length
    (largest remainder, at least one per segment)."""
    lens = np.diff(cuts)
    share = target * lens / lens.sum()
    cnt = np.maximum(1, np.floor(share).astype(int))
    for s in np.argsort(-(share - np.floor(share))):
        if cnt.sum() >= target:
            break
        cnt[s] += 1
    edges = [cuts[0]]
    for s, n in enumerate(cnt):
        edges += list(cuts[s] + lens[s] * np.arange(1, n + 1) / n)
    return np.array(edges)


def build(length, h, nx, ny, patch=True, plane_strain=False, feet=None):
    """Structured Q9 mesh of the stator (nx x ny elements over [0, length] x [-h/2, h/2]),
    the patch layer on top (over [X1, X2]) and optionally feet: blocks (width, height)
    centred at the given x under the stator. Every block edge is a mesh line, so the
    layers share nodes (perfect bond). Returns K, M (sparse CSC), node coordinates and
    the stator mid-line (y = 0) node ids sorted by x."""
    dy = h / ny
    # layers: (y_bottom, y_top, rows, (E, nu, rho), x-ranges)
    layers = [(-h / 2, h / 2, ny, (E, NU, RHO), [(0.0, length)])]
    cuts = [0.0, length]
    if patch:
        layers.append((h / 2, h / 2 + HP, max(1, round(HP / dy)), (EP, NUP, RHOP), [(X1, X2)]))
        cuts += [X1, X2]
    if feet:
        (fw, fh), xs = feet
        rng = [(x - fw / 2, x + fw / 2) for x in xs]
        layers.insert(0, (-h / 2 - fh, -h / 2, max(1, round(fh / dy)), (E, NU, RHO), rng))
        cuts += [c for r in rng for c in r]
    if patch and not feet:
        # symmetric and nested: nx = 28 k gives (6k, 16k, 6k) elements over the three segments
        end = 6 * (nx // 28) if nx % 28 == 0 else round(nx * X1 / length)
        xe = np.concatenate([np.linspace(0, X1, end + 1), np.linspace(X1, X2, nx - 2 * end + 1)[1:],
                             np.linspace(X2, length, end + 1)[1:]])
    elif len(cuts) > 2:
        xe = split(np.array(sorted(set(cuts))), nx)
    else:
        xe = np.linspace(0.0, length, nx + 1)
    ye, emat, erng = [layers[0][0]], [], []
    for y0, y1, rows, mat, rng in layers:
        ye += list(y0 + (y1 - y0) * np.arange(1, rows + 1) / rows)
        emat += [mat] * rows
        erng += [rng] * rows
    ye = np.array(ye)
    xg = np.empty(2 * len(xe) - 1)
    xg[0::2], xg[1::2] = xe, 0.5 * (xe[1:] + xe[:-1])
    yg = np.empty(2 * len(ye) - 1)
    yg[0::2], yg[1::2] = ye, 0.5 * (ye[1:] + ye[:-1])
    ncol = len(xg)
    groups = {}  # (dx, dy, material) -> list of global node-index arrays (9,)
    loc_i = np.tile([0, 1, 2], 3)
    loc_j = np.repeat([0, 1, 2], 3)
    xmid = 0.5 * (xe[1:] + xe[:-1])
    for ej in range(len(ye) - 1):
        for ei in range(len(xe) - 1):
            if not any(a < xmid[ei] < b for a, b in erng[ej]):
                continue
            key = (round(xe[ei + 1] - xe[ei], 15), round(ye[ej + 1] - ye[ej], 15), emat[ej])
            ids = (2 * ej + loc_j) * ncol + (2 * ei + loc_i)
            groups.setdefault(key, []).append(ids)
    used = np.unique(np.concatenate([np.concatenate(v) for v in groups.values()]))
    renum = -np.ones(len(xg) * len(yg), dtype=np.int64)
    renum[used] = np.arange(len(used))
    coords = np.column_stack([xg[used % ncol], yg[used // ncol]])
    rows, cols, kv, mv = [], [], [], []
    for (dx, dyy, mat), lst in groups.items():
        ke, me = q9_matrices(dx, dyy, dmatrix(mat[0], mat[1], plane_strain), mat[2], B)
        nodes = renum[np.array(lst)]                     # (ne, 9)
        dofs = np.empty((len(lst), 18), dtype=np.int64)
        dofs[:, 0::2], dofs[:, 1::2] = 2 * nodes, 2 * nodes + 1
        rows.append(np.repeat(dofs, 18, axis=1).ravel())
        cols.append(np.tile(dofs, (1, 18)).ravel())
        kv.append(np.tile(ke.ravel(), len(lst)))
        mv.append(np.tile(me.ravel(), len(lst)))
    n = 2 * len(used)
    r, c = np.concatenate(rows), np.concatenate(cols)
    K = sp.coo_matrix((np.concatenate(kv), (r, c)), shape=(n, n)).tocsc()
    M = sp.coo_matrix((np.concatenate(mv), (r, c)), shape=(n, n)).tocsc()
    mid = np.where(np.abs(coords[:, 1]) < 1e-12 * h)[0]
    mid = mid[np.argsort(coords[mid, 0])]
    return K, M, coords, mid


def solve(K, M, coords, mid, n_elastic, shift_hz):
    """First n_elastic elastic modes: list of (f_Hz, kind, axial share, ux_mid, uy_mid); axial
    share = rms u_x / (rms u_x + rms u_y) along the stator mid-line."""
    sigma = (2 * math.pi * shift_hz) ** 2
    lam, vec = spla.eigsh(K, k=n_elastic + 3, M=M, sigma=sigma, which="LM")
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    f = np.sqrt(np.abs(lam)) / (2 * math.pi)
    rigid = f[:3]
    if rigid.max() > 1e-3 * f[3]:
        raise RuntimeError(f"rigid-body modes not near zero: {rigid}")
    out = []
    for k in range(3, len(lam)):
        ux, uy = vec[2 * mid, k], vec[2 * mid + 1, k]
        rx, ry = math.sqrt(np.mean(ux ** 2)), math.sqrt(np.mean(uy ** 2))
        share = rx / (rx + ry)  # 0: pure transverse mid-line motion, 1: pure axial
        out.append((f[k], "bending" if share < 0.5 else "axial", share, ux, uy))
    return out, rigid


def zero_crossings(x, y):
    s = np.sign(y)
    i = np.where(s[:-1] * s[1:] < 0)[0]
    return x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i])


# ---------------------------------------------------------------- closed forms for the bar
def timoshenko_free_free(length, h, youngs, rho, nu, fmax, n):
    """First n bending frequencies (Hz) of an exact free-free Timoshenko beam (per unit width):
    state (w, w', phi, phi'); free ends: phi' = 0 and w' - phi = 0."""
    A, I = h, h ** 3 / 12
    kga = 10 * (1 + nu) / (12 + 11 * nu) * youngs / (2 * (1 + nu)) * A
    ei = youngs * I

    def det(f):
        w2 = (2 * math.pi * f) ** 2
        a = np.array([[0, 1, 0, 0],
                      [-rho * A * w2 / kga, 0, 0, 1],
                      [0, 0, 0, 1],
                      [0, -kga / ei, (kga - rho * I * w2) / ei, 0]])
        t = scipy.linalg.expm(a * length)
        cols = t[:, [0, 1]] + np.column_stack([np.zeros(4), t[:, 2]])  # y0 = (a, c, c, 0)
        bc = np.array([cols[3], cols[1] - cols[2]])                    # phi'(L), w'(L) - phi(L)
        return np.linalg.det(bc) / (1 + np.abs(bc).max() ** 2)

    grid = np.linspace(fmax * 1e-3, fmax, 4000)
    vals = np.array([det(f) for f in grid])
    roots = []
    for i in np.where(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
        roots.append(scipy.optimize.brentq(det, grid[i], grid[i + 1], xtol=1e-9))
        if len(roots) == n:
            break
    return roots


def validate(quick):
    """Slender free-free steel bars, plane stress, no patch: L/h = 50 (h = 5 mm, L = 250 mm;
    bending against Euler-Bernoulli and exact Timoshenko, first axial mode against c/2L) and
    L/h = 100 (L = 500 mm; bending against Euler-Bernoulli, where shear is negligible)."""
    h = 5e-3
    r = math.sqrt(h * h / 12)
    c = math.sqrt(E / RHO)
    ok = True
    for slender, (nx, ny), n_el in ((50, (100, 2) if quick else (250, 4), 12), (100, (200, 2) if quick else (400, 2), 4)):
        length = slender * h
        K, M, coords, mid = build(length, h, nx, ny, patch=False)
        modes, _ = solve(K, M, coords, mid, n_el, 20.0 / (slender / 50) ** 2)
        bend = [m[0] for m in modes if m[1] == "bending"][:3]
        axial = [m[0] for m in modes if m[1] == "axial"][:1]
        eb = [(bl / length) ** 2 * r * c / (2 * math.pi) for bl in (4.73004, 7.85320, 10.99561)]
        tim = timoshenko_free_free(length, h, E, RHO, NU, 1.2 * eb[2], 3)
        print(f"Validation: free-free bar L/h = {slender} (L = {length * 1e3:.0f} mm, h = 5 mm), {nx}x{ny} Q9, plane stress")
        print("  mode            2-D/Hz    Euler-B./Hz  diff/%   Timoshenko/Hz  diff/%")
        for i in range(3):
            d_eb = 100 * (bend[i] / eb[i] - 1)
            d_t = 100 * (bend[i] / tim[i] - 1)
            ok &= abs(d_t) < 0.1 and (slender < 100 or abs(d_eb) < 0.5)
            print(f"  bending {i + 1}  {bend[i]:12.3f}  {eb[i]:12.3f}  {d_eb:+7.3f}  {tim[i]:12.3f}  {d_t:+7.3f}")
        if axial and slender == 50:
            ax = c / (2 * length)
            d_ax = 100 * (axial[0] / ax - 1)
            ok &= abs(d_ax) < 0.5
            print(f"  axial 1    {axial[0]:12.3f}  {ax:12.3f}  {d_ax:+7.3f}   (c/2L, c = sqrt(E/rho))")
    print("  criteria: 2-D vs exact Timoshenko < 0.1 %; vs Euler-Bernoulli < 0.5 % at L/h = 100 (at L/h = 50 "
          "shear and rotary inertia alone take mode 3 ~0.8 % below Euler-Bernoulli); axial vs c/2L < 0.5 %")
    return ok, None


# ---------------------------------------------------------------- stator
def stator(nx, ny, patch=True, plane_strain=False, n_elastic=7, feet=None):
    t0 = time.time()
    K, M, coords, mid = build(L, H, nx, ny, patch=patch, plane_strain=plane_strain, feet=feet)
    modes, _ = solve(K, M, coords, mid, n_elastic, 2000.0)
    nodes = zero_crossings(coords[mid, 0], modes[0][4]) * 1e3
    return dict(modes=modes, nodes=nodes, ndof=K.shape[0], secs=time.time() - t0, nx=nx, ny=ny)


def fmt_row(i, f_khz, kind, ratio):
    fr, fk = FRAME[i]
    th = THESIS[i]
    return (f"  {i + 1}  {f_khz:9.3f}  {kind:7s} {ratio:6.3f}  {fr:9.3f} {fk:7s}  {th:7.2f}"
            f"  {100 * (f_khz / fr - 1):+7.2f}  {100 * (f_khz / th - 1):+7.2f}  {100 * (fr / th - 1):+7.2f}")


def main(argv):
    ap = argparse.ArgumentParser(prog="tools/plot check-plane-stress", description=__doc__.strip().splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse 28x5 mesh only")
    ap.add_argument("--fine", action="store_true", help="add a 224x40 mesh to the convergence (~30 s more)")
    args = ap.parse_args(argv)
    t_start = time.time()
    ok, _ = validate(args.quick)
    print(f"  validation {'PASSED' if ok else 'FAILED'}\n")

    meshes = [(28, 5)] if args.quick else [(28, 5), (56, 10), (112, 20)] + ([(224, 40)] if args.fine else [])
    print("Mesh convergence, plane stress (frequencies in kHz; nx x ny elements in the stator; the patch "
          "gets max(1, round(0.5 mm / dy)) element rows; with the patch nx = 28k is split 6k, 16k, 6k over [0, x1], [x1, x2], [x2, L])")
    allruns = {}
    for patch in (True, False):
        print(f"  {'stator + patch' if patch else 'bare stator'}")
        print("  mesh      dofs   " + "  ".join(f"   f{i + 1}  " for i in range(7)) + "   mode-1 nodes/mm   s")
        runs = allruns[patch] = {}
        for nx, ny in meshes:
            r = stator(nx, ny, patch=patch)
            runs[(nx, ny)] = r
            fs = "  ".join(f"{m[0] / 1e3:8.3f}" for m in r["modes"])
            nd = " ".join(f"{x:.3f}" for x in r["nodes"])
            print(f"  {nx:3d}x{ny:<3d} {r['ndof']:7d}  {fs}   {nd}   {r['secs']:.1f}")
        if len(meshes) >= 3:
            f1, f2, f3 = (np.array([m[0] for m in runs[k]["modes"]]) for k in meshes[-3:])
            with np.errstate(divide="ignore", invalid="ignore"):
                p = np.log(np.abs((f2 - f1) / (f3 - f2))) / math.log(2)
            print("  last refinement/%: " + "  ".join(f"{100 * (f3[i] / f2[i] - 1):+.4f}" for i in range(7)))
            print("  observed order:    " + "  ".join(f"{x:7.1f}" for x in p))
    runs = allruns[True]
    fine = runs[meshes[-1]]

    print(f"\n(b) stator + patch, plane stress, {fine['nx']}x{fine['ny']} mesh: "
          "ax = rms u_x / (rms u_x + rms u_y) on the stator mid-line")
    print("  n  2-D/kHz    kind       ax  frame/kHz kind     thesis  2D-frm%  2D-ths%  frm-ths%")
    for i, m in enumerate(fine["modes"]):
        print(fmt_row(i, m[0] / 1e3, m[1], m[2]))
    print("  mode-1 nodes (mid-line u_y = 0): " + ", ".join(f"{x:.3f} mm" for x in fine["nodes"])
          + "   (frame: 6.453, 21.547 mm)")

    nxo, nyo = meshes[-1]
    bare = allruns[False][meshes[-1]]
    print(f"\n(a) bare stator (no patch), plane stress, {nxo}x{nyo} mesh")
    print("  n  2-D/kHz    kind       ax  frame(bare)/kHz  2D-frm%   thesis  2D-ths%")
    for i, m in enumerate(bare["modes"]):
        print(f"  {i + 1}  {m[0] / 1e3:9.3f}  {m[1]:7s} {m[2]:6.3f}  {FRAME_BARE[i]:12.3f}  "
              f"{100 * (m[0] / 1e3 / FRAME_BARE[i] - 1):+8.2f}  {THESIS[i]:7.2f}  {100 * (m[0] / 1e3 / THESIS[i] - 1):+7.2f}")
    print("  mode-1 nodes: " + ", ".join(f"{x:.3f} mm" for x in bare["nodes"]) + "   (Euler-Bernoulli: 6.276, 21.724 mm)")

    pe = stator(nxo, nyo, patch=True, plane_strain=True)
    print(f"\n(c) stator + patch, PLANE STRAIN, {nxo}x{nyo} mesh (sensitivity only)")
    print("  n  2-D/kHz    kind       ax  vs plane stress%   thesis  2D-ths%")
    ps = fine
    for i, m in enumerate(pe["modes"]):
        print(f"  {i + 1}  {m[0] / 1e3:9.3f}  {m[1]:7s} {m[2]:6.3f}  {100 * (m[0] / ps['modes'][i][0] - 1):+10.2f}"
              f"       {THESIS[i]:7.2f}  {100 * (m[0] / 1e3 / THESIS[i] - 1):+7.2f}")
    nxf, nyf = (28, 5) if args.quick else (56, 10)
    print(f"\n(d) ILLUSTRATION ONLY: stator + patch + two steel feet (width x height, centred at "
          f"x = 8.0 and 23.1 mm, under the stator), plane stress, {nxf}x{nyf}; the thesis' feet are unknown")
    print("  feet/mm   " + "  ".join(f"   f{i + 1}  " for i in range(7)))
    base = stator(nxf, nyf)
    print("  none      " + "  ".join(f"{m[0] / 1e3:8.3f}" for m in base["modes"]))
    for fw, fh in ((1e-3, 1e-3), (2e-3, 1e-3), (2e-3, 2e-3)):
        r = stator(nxf, nyf, feet=((fw, fh), (8.0e-3, 23.1e-3)))
        tag = f"{fw * 1e3:.0f}x{fh * 1e3:.0f}"
        print(f"  {tag:8s}  " + "  ".join(f"{m[0] / 1e3:8.3f}" for m in r["modes"])
              + "   kinds " + "".join(m[1][0] for m in r["modes"]))
    print("  thesis    " + "  ".join(f"{t:8.2f}" for t in THESIS))
    print(f"\ntotal {time.time() - t_start:.1f} s")
    return 0 if ok else 1

