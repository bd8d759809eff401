"""The census audit of reclassified sweep points (issue 29): an old and a new CSV of the
same study, the class shares' moves in binomial standard errors, and every point whose
class changed audited with `gallop basins` and `gallop simulate`.

  tools/plot reclassified --pair OLD.csv NEW.csv [--pair ...] --out results/reclassified.md
  tools/plot reclassified --old-dir OLD --new-dir NEW table_limit feet_nominal friction/speed_feet ...
      [--gallop build/gallop] [--old-gallop OLD_BINARY] [--studies studies/] [--threads 2] [--max-points N] [--no-census]

A map is a sweep CSV; its `#` lines give the study (study=NAME, found under --studies),
the design keys the study fixes (`fixed:`: the base design's and [fixed]'s) and the run
window (`run:`). The old and new CSV must be of one study (study, fixed, run) on one grid
(the same axis values row by row); else exit 2.

Share test: per class, z = (new share - old share) / sqrt(p (1 - p) / n), p the old share
(floored at 1/n, one point, so a class the old map lacks has a finite z); |z| > 2 flagged.

The audit of a point whose `class` differs (the period is ignored). Its design is the
study's: `--config` the base design file (studies/designs/BASE.toml; none for "device"),
`--set` every `fixed:` key, `--set` the point's axis values as the CSV prints them; the run
is the map's (`run:` transient, impacts, max_events, max_periods, small_angle_limit).
The releases: the map's release state (h, p) = (init.height, init.phase: the study's, else
the defaults) and, at each scale s in 1e-12, 1e-9, 1e-6, 1e-3, the 3 x 3 grid
h (1 - s), h, h (1 + s) x p, p + 2 pi s, p + 4 pi s (downwards from p where that passes
2 pi); a heave + pitch body also init.pitch 0, s, 2 s rad. 33 releases (heave) or 105
(pitch) per point, the exact release among them. A root's last bits moved by the new
engine act as a perturbation of the state of relative size ~1e-16 at one impact; one
that decides the class does so because the point sits on a basin boundary or in a
sensitive (chaotic) transient, and there perturbations of 1e-12 .. 1e-3 of the release
reach the other side: the old class reappears among the releases. Height and phase move
the first impact's two section coordinates (phase, velocity) independently, so they span
the heave-only section's neighbourhood; pitch adds the pitch direction.

Kinds, the first that holds:
  coexisting      the census at the map's window finds both the old and the new class;
  long_transient  the point is chaotic and its transient is longer than the map's: an
                  adaptive run at the exact release (`gallop simulate --json`, the map's
                  design, --max-transient 100 T, T the map's transient points) has
                  window_transient_points > T (or ended unsettled before its transient
                  ended), and the motion seen is chaotic: the old or the new class, a
                  census release or the adaptive run's is chaotic, or a Lyapunov
                  exponent > 0 (the old or new row's, or the adaptive run's);
  sticking_reset  the motion sticks (the old or new row: sticks=true, unsettled_reason
                  superstable or a -inf exponent), so every release is carried onto the
                  same lift-off state at the first stick and no release census can split
                  it; and the point's own axis values moved by a relative -s, +s (s in
                  the scales above; 16 runs of a two-axis map, exact release, the map's
                  window), with the census at the exact design, give both classes: the
                  chaotic flights between sticks amplify the lift-off's last bits, so the class is theirs, not
                  the physics' (the decision's "a class decided by the last bits");
  coexisting      (second census) else 256 random releases in the largest scale's box
                  (`gallop basins --samples 256 --seed 1`) find both classes;
  sticking_reset  (second look) else, where the motion sticks, the axis values moved by
                  the last bits themselves (a relative k 1e-15, k = 1, 2, 3, 5, 8, 13,
                  21, 34, a few units in the last place, and 1e-13, 1e-11; both signs)
                  give both classes;
  old_last_bits   (with --old-gallop) else the old binary at the design moved by its
                  last bits (the same moves) gives the new class, where at the exact
                  design (the old row) it gave the old one: the old release's own class
                  was decided by those bits;
  neither         anything else: a bug to find (listed in full with every census).
"""
import argparse
import concurrent.futures
import math
import os
import subprocess
import sys
import tempfile
import time
import json

from . import readers as rd
from .gallop import ROOT, find_gallop

PROG = "tools/plot reclassified"
SCALES = (1e-12, 1e-9, 1e-6, 1e-3)
# A design moved by its last bits (a few units in the last place of a double, 2.2e-16 relative).
ULP_SCALES = tuple(k * 1e-15 for k in (1, 2, 3, 5, 8, 13, 21, 34)) + (1e-13, 1e-11)
TWO_PI = 2 * math.pi
RUN_OPTIONS = ("transient", "impacts", "max_events", "max_periods", "small_angle_limit")
# The classifier's settings `gallop basins` and `simulate` take no option for: a map's must be the defaults.
CLASSIFIER_DEFAULTS = {"max_period": "64", "repeats": "3", "phase_tolerance": "1e-06", "velocity_tolerance": "1e-06"}
RELEASE_DEFAULTS = {"init.height": 1.375e-05, "init.phase": 0.0, "init.pitch": 0.0}
LONG_TRANSIENT_FACTOR = 100
WIDE_SAMPLES = 256  # the second census, of the points the first does not split
KINDS = ("coexisting", "long_transient", "sticking_reset", "old_last_bits", "neither")


class Map:
    """One map: its name, the old and new rows, axes, study and the audit's design and run."""

    def __init__(self, name, old_path, new_path, studies_dir):
        self.name = name
        self.old_path, self.new_path = old_path, new_path
        old_meta, self.axes, self.old = rd.read_sweep(old_path)
        new_meta, new_axes, self.new = rd.read_sweep(new_path)
        check_same(old_path, new_path, old_meta, new_meta, self.axes, new_axes, self.old, self.new)
        self.meta, self.old_meta = new_meta, old_meta
        self.fixed = parse_pairs(new_meta.get("fixed", ""))
        self.run = parse_pairs(new_meta.get("run", ""))
        self.study_path, self.base = study_file(new_path, new_meta, studies_dir)
        for k, v in CLASSIFIER_DEFAULTS.items():
            if k in self.run and rd.to_float(self.run[k]) != float(v):
                raise rd.InputError(f"{new_path}: run: {k}={self.run[k]}: gallop basins takes the default {v} only")

    def design_args(self, row):
        """--config/--set of one point's design (the base, the fixed keys, its axis values)."""
        args = ["--config", self.base] if self.base else []
        for k, v in self.fixed.items():
            args += ["--set", f"{k}={v}"]
        for k in self.axes:
            args += ["--set", f"{k}={row[k]}"]
        return args

    def run_args(self):
        args = []
        for k in RUN_OPTIONS:
            v = self.run.get(k)
            if v is None or (k in ("max_events", "max_periods") and v == "0") or v == "auto":
                continue
            args += [f"--{k.replace('_', '-')}", v]
        return args

    def transient_points(self):
        t = self.run.get("transient", "auto")
        return int(t) if t.isdigit() else None

    def release(self, row, key):
        """The point's release value of an init.* key: its axis, the fixed keys, else the default."""
        if key in self.axes:
            return float(row[key])
        if key in self.fixed:
            return float(self.fixed[key])
        return RELEASE_DEFAULTS[key]

    def pitch(self):
        return self.fixed.get("model.pitch") == "true"

    def reclassified(self):
        return [(o, n) for o, n in zip(self.old, self.new) if o["class"] != n["class"]]


def parse_pairs(text):
    """`k=v k=v` as an ordered dict (values keep their text)."""
    out = {}
    for word in text.split():
        if "=" in word:
            k, v = word.split("=", 1)
            out[k] = v
    return out


def check_same(old_path, new_path, old_meta, new_meta, old_axes, new_axes, old, new):
    """Exit-2 errors for CSVs of different studies or grids."""
    for k in ("study", "fixed", "run"):
        if old_meta.get(k, "").split(" fingerprint=")[0] != new_meta.get(k, "").split(" fingerprint=")[0]:
            raise rd.InputError(f"{new_path}: {k} differs from {old_path}'s: not the same study")
    if old_axes != new_axes or len(old) != len(new):
        raise rd.InputError(f"{new_path}: axes or points differ from {old_path}'s: not the same grid")
    for o, n in zip(old, new):
        if any(o[k] != n[k] for k in ["index"] + old_axes):
            raise rd.InputError(f"{new_path}: point {n['index']}: axis values differ from {old_path}'s: "
                                "not the same grid")


def study_file(csv_path, meta, studies_dir):
    """(the study file, the base design file or None) of a CSV's `study=` line."""
    name = meta.get("study", "").split()[0] if meta.get("study") else ""
    if not name:
        raise rd.InputError(f"{csv_path}: no '# study=' line (not a sweep of a study)")
    path = os.path.join(studies_dir, name)
    try:
        import tomllib
        with open(path, "rb") as f:
            study = tomllib.load(f)
    except OSError:
        raise rd.InputError(f"{path}: cannot read the study of {csv_path} (give --studies DIR)")
    except Exception as e:  # noqa: BLE001 - tomllib's error or an old Python without it
        raise rd.InputError(f"{path}: cannot parse the study ({e})")
    base = study.get("base", "device")
    if base == "device":
        return path, None
    design = os.path.join(studies_dir, "designs", f"{base}.toml")
    if not os.path.isfile(design):  # a study outside studies/: the repository's named design
        design = os.path.join(ROOT, "studies", "designs", f"{base}.toml")
    if not os.path.isfile(design):
        raise rd.InputError(f"{design}: the base design of {path} is missing")
    return path, design


def release_grids(m, row):
    """The census' --grid argument lists, one per scale (each includes the exact release)."""
    h, p = m.release(row, "init.height"), m.release(row, "init.phase")
    out = []
    for s in SCALES:
        dh = s * abs(h) if h else s * 1e-6
        dp = TWO_PI * s
        lo = p if p + 2 * dp < TWO_PI else p - 2 * dp
        grid = ["--grid", f"init.height={h - dh!r}:{h + dh!r}:3", "--grid", f"init.phase={lo!r}:{lo + 2 * dp!r}:3"]
        if m.pitch():
            q = m.release(row, "init.pitch")
            grid += ["--grid", f"init.pitch={q!r}:{q + 2 * s!r}:3"]
        out.append(grid)
    return out


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {out.returncode}: {out.stderr.strip().splitlines()[-1:]}")
    return out.stdout


def census(exe, m, row, tmp):
    """{class: releases} of the census at the map's window around the map's release."""
    counts = {}
    path = os.path.join(tmp, f"census_{row['index']}.csv")
    for grid in release_grids(m, row):
        run([exe, "basins"] + m.design_args(row) + m.run_args() + grid + ["--out", path, "--quiet", "--threads", "1",
                                                                          "--force"])
        _, _, rows = rd.read_table(path, need=("class",))
        for r in rows:
            counts[r["class"]] = counts.get(r["class"], 0) + 1
    os.remove(path)
    return counts


def adaptive(exe, m, row):
    """The adaptive run at the exact release: (class, lyapunov, transient points, unsettled_reason)."""
    t = m.transient_points() or 1000
    args = [a for a in m.run_args() if a]
    keep = []
    i = 0
    while i < len(args):  # the map's bounds, not its fixed window
        if args[i] in ("--transient", "--impacts"):
            i += 2
            continue
        keep.append(args[i])
        i += 1
    j = json.loads(run([exe, "simulate"] + m.design_args(row) + keep +
                       ["--max-transient", str(LONG_TRANSIENT_FACTOR * t), "--json"]))
    return j["class"], j.get("lyapunov"), j.get("window_transient_points"), j.get("unsettled_reason", "")


def positive(text_or_number):
    try:
        return float(text_or_number) > 0
    except (TypeError, ValueError):
        return False


def audit_point(exe, m, old, new, tmp, old_exe=None):
    """One reclassified point's record: its census, the adaptive run and its kind."""
    rec = {"index": old["index"], "axes": {k: old[k] for k in m.axes}, "old": old["class"], "new": new["class"]}
    rec["census"] = census(exe, m, old, tmp)
    if old["class"] in rec["census"] and new["class"] in rec["census"]:
        rec["kind"] = "coexisting"
        return rec
    cls, lyap, tpoints, reason = adaptive(exe, m, old)
    rec["adaptive"] = {"class": cls, "lyapunov": lyap, "transient_points": tpoints, "unsettled_reason": reason}
    t = m.transient_points() or 0
    longer = (tpoints is not None and tpoints > t) or cls == "unsettled"
    chaotic = ("chaotic" in (old["class"], new["class"], cls) or "chaotic" in rec["census"]
               or any(positive(x) for x in (old.get("lyapunov"), new.get("lyapunov"), lyap)))
    if longer and chaotic:
        rec["kind"] = "long_transient"
        return rec
    rec["design"] = design_census(exe, m, old)
    seen = set(rec["design"]) | set(rec["census"])  # the exact design's classes count too
    if sticks(old, new) and old["class"] in seen and new["class"] in seen:
        rec["kind"] = "sticking_reset"
        return rec
    rec["wide"] = wide_census(exe, m, old, tmp)
    if old["class"] in rec["wide"] and new["class"] in rec["wide"]:
        rec["kind"] = "coexisting"
        return rec
    if sticks(old, new):
        rec["design_ulps"] = design_census(exe, m, old, ULP_SCALES)
        seen |= set(rec["design_ulps"])
        if old["class"] in seen and new["class"] in seen:
            rec["kind"] = "sticking_reset"
            return rec
    if old_exe:
        # The old binary itself at the design moved by its last bits: the new class there
        # (the old one is its own run at the exact design, the old row) says the old
        # release's class was decided by those bits too.
        rec["old_ulps"] = design_census(old_exe, m, old, ULP_SCALES)
        if new["class"] in rec["old_ulps"]:
            rec["kind"] = "old_last_bits"
            return rec
    rec["kind"] = "neither"
    return rec


def wide_census(exe, m, row, tmp):
    """{class: releases} of WIDE_SAMPLES random releases in the box of the largest scale."""
    h, p, s = m.release(row, "init.height"), m.release(row, "init.phase"), SCALES[-1]
    dh, dp = (s * abs(h) if h else s * 1e-6), TWO_PI * s
    lo = p if p + 2 * dp < TWO_PI else p - 2 * dp
    box = ["--range", f"init.height={h - dh!r}:{h + dh!r}", "--range", f"init.phase={lo!r}:{lo + 2 * dp!r}"]
    if m.pitch():
        q = m.release(row, "init.pitch")
        box += ["--range", f"init.pitch={q!r}:{q + 2 * s!r}"]
    path = os.path.join(tmp, f"wide_{row['index']}.csv")
    run([exe, "basins"] + m.design_args(row) + m.run_args() + box +
        ["--samples", str(WIDE_SAMPLES), "--seed", "1", "--out", path, "--quiet", "--threads", "1", "--force"])
    _, _, rows = rd.read_table(path, need=("class",))
    os.remove(path)
    counts = {}
    for r in rows:
        counts[r["class"]] = counts.get(r["class"], 0) + 1
    return counts


def sticks(old, new):
    """The motion sticks (a foot comes to rest on the floor and lifts off at the drive's phase):
    a row's sticks=true, unsettled_reason=superstable or a -inf exponent."""
    return any(r.get("sticks") == "true" or r.get("unsettled_reason") == "superstable" or r.get("lyapunov") == "-inf"
               for r in (old, new))


def design_census(exe, m, row, scales=SCALES):
    """{class: runs} of the exact release at the map's window with one axis value moved by a
    relative -s, +s (s in SCALES; a zero value: +s only); moves gallop refuses are left out."""
    counts = {}
    for k in m.axes:
        try:
            x = float(row[k])
        except ValueError:
            continue  # a string-valued axis (floor.material)
        moved = [x * (1 + d * s) for s in scales for d in (-1, 1)] if x else list(scales)
        for v in moved:
            out = subprocess.run([exe, "simulate"] + m.design_args(row) + ["--set", f"{k}={v!r}"] + m.run_args() +
                                 ["--json"], capture_output=True, text=True)
            if out.returncode == 0:
                c = json.loads(out.stdout)["class"]
                counts[c] = counts.get(c, 0) + 1
    return counts


def share_table(m):
    """[(class, old count, new count, z)] over every class of either map."""
    n = len(m.old)
    counts = {}
    for rows, col in ((m.old, 0), (m.new, 1)):
        for r in rows:
            counts.setdefault(r["class"], [0, 0])[col] += 1
    out = []
    for c, (a, b) in sorted(counts.items(), key=lambda kv: -kv[1][0]):
        p = max(a / n, 1 / n)
        se = math.sqrt(p * (1 - p) / n) if p < 1 else 1 / n
        out.append((c, a, b, (b - a) / n / se))
    return out


def transitions(pairs):
    t = {}
    for o, n in pairs:
        t[(o["class"], n["class"])] = t.get((o["class"], n["class"]), 0) + 1
    return sorted(t.items(), key=lambda kv: -kv[1])


def audit_map(exe, m, threads, max_points, old_exe=None):
    """The audit records of a map's reclassified points (the first max_points), in index order."""
    pairs = m.reclassified()
    if max_points is not None:
        pairs = pairs[:max_points]
    with tempfile.TemporaryDirectory(prefix="gallop_reclassified_") as tmp:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, threads)) as pool:
            return list(pool.map(lambda p: audit_point(exe, m, p[0], p[1], tmp, old_exe), pairs))


def fmt_number(x):
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def fmt_census(counts):
    return ", ".join(f"{c} {k}" for c, k in sorted(counts.items(), key=lambda kv: -kv[1]))


def map_section(m, records, seconds, audited_all):
    n, pairs = len(m.old), m.reclassified()
    out = [f"## {m.name}", "",
           f"{m.old_path} (old, version {m.old_meta.get('version', '?')}) against {m.new_path} "
           f"(new, version {m.meta.get('version', '?')}); study {m.meta.get('study', '?').split()[0]}, run "
           f"transient={m.run.get('transient', '?')} impacts={m.run.get('impacts', '?')}.", "",
           f"{n} points, {len(pairs)} reclassified ({100 * len(pairs) / max(1, n):.2f} %); "
           f"{sum(1 for o, nw in zip(m.old, m.new) if o == nw)} rows identical in every column."]
    if records is not None:
        out.append(f"Audited {len(records)} of them in {seconds:.1f} s wall" +
                   ("." if audited_all else f" (--max-points: the first {len(records)} only)."))
    out += ["", "| class | old | new | (new - old) / SE | beyond 2 SE |", "|---|---:|---:|---:|---|"]
    for c, a, b, z in share_table(m):
        out.append(f"| {c} | {a} | {b} | {z:+.2f} | {'**yes**' if abs(z) > 2 else 'no'} |")
    if not pairs:
        return out + [""]
    kinds = {}
    for r in records or []:
        kinds.setdefault((r["old"], r["new"]), dict.fromkeys(KINDS, 0))[r["kind"]] += 1
    out += ["", "| old -> new | points | " + " | ".join(KINDS) + " |", "|---|---:|" + "---:|" * len(KINDS)]
    for (o, nw), k in transitions(pairs):
        row = kinds.get((o, nw), {})
        out.append(f"| {o} -> {nw} | {k} | " + " | ".join(str(row.get(x, "")) for x in KINDS) + " |")
    if records is not None:
        total = {x: sum(1 for r in records if r["kind"] == x) for x in KINDS}
        out += ["", "Kinds: " + ", ".join(f"{x} {total[x]}" for x in KINDS) + "."]
        neither = [r for r in records if r["kind"] == "neither"]
        if neither:
            out += ["", "The `neither` points:", "",
                    "| index | " + " | ".join(m.axes) + " | old | new | census (4 x 9 runs) | adaptive run |"
                    " moved axes | 256 releases | axes moved by ulps | the same, old binary |",
                    "|---:|" + "---|" * (len(m.axes) + 8)]
            for r in neither:
                a = r.get("adaptive", {})
                reason = f" ({a['unsettled_reason']})" if a.get("unsettled_reason") else ""
                out.append(f"| {r['index']} | " + " | ".join(r["axes"][k] for k in m.axes) +
                           f" | {r['old']} | {r['new']} | {fmt_census(r['census'])} | {a.get('class')}{reason}, "
                           f"transient {a.get('transient_points')}, lyapunov {fmt_number(a.get('lyapunov'))} | "
                           f"{fmt_census(r.get('design', {}))} | {fmt_census(r.get('wide', {}))} | "
                           f"{fmt_census(r.get('design_ulps', {}))} | {fmt_census(r.get('old_ulps', {}))} |")
    return out + [""]


def maps_of(a, p):
    """The Map of every --pair and every NAME under --old-dir/--new-dir (exit 2 on bad input)."""
    todo = [(os.path.splitext(os.path.basename(n))[0], o, n) for o, n in a.pair or []]
    if a.names and not (a.old_dir and a.new_dir):
        p.error("map NAMEs need --old-dir and --new-dir")
    for name in a.names:
        todo.append((name, os.path.join(a.old_dir, name + ".csv"), os.path.join(a.new_dir, name + ".csv")))
    if not todo:
        p.error("nothing to audit: give --pair OLD NEW or --old-dir, --new-dir and map names")
    for _, o, n in todo:
        for path in (o, n):
            if not os.path.isfile(path):
                raise rd.InputError(f"{path}: no such file")
    return [Map(name, o, n, a.studies) for name, o, n in todo]


def header(argv, exe):
    return ["# Reclassified sweep points: the census audit (issue 29)", "",
            f"Generated by `tools/plot reclassified {' '.join(argv)}` with {exe or 'no binary (--no-census)'}.", "",
            "Old and new: the same study's CSV made by two binaries. Share test: per class, (new share - old share)"
            " / sqrt(p (1 - p) / n), p the old share (floored at 1/n). A reclassified point (its `class` differs;"
            " the period is ignored) is audited: a census with `gallop basins` at its design and the map's run window"
            " over 33 releases (the map's release (h, p) and, at scales s = 1e-12, 1e-9, 1e-6, 1e-3, the 3 x 3 grid"
            " h (1 - s) .. h (1 + s) x p .. p + 4 pi s; with pitch also init.pitch 0 .. 2 s rad).",
            "Kinds, the first that holds: `coexisting`, the census finds both the old and the new class;"
            " `long_transient`, the point is chaotic (the old, new, a census or the adaptive run's class is chaotic,"
            f" or a Lyapunov exponent > 0) and an adaptive run at the exact release (`gallop simulate`,"
            f" --max-transient {LONG_TRANSIENT_FACTOR} x the map's transient) keeps a transient longer than the"
            " map's (window_transient_points > the map's transient, or unsettled); `sticking_reset`, the motion"
            " sticks (sticks=true, unsettled superstable or a -inf exponent in the old or new row: the first stick"
            " carries every release onto one lift-off state, so no release census can split it) and the point's"
            " axis values moved by a relative -s, +s at the same scales (exact release, the map's window), with the"
            " census at the exact design, give both classes; `coexisting` again when a second census of 256"
            " random releases in the 1e-3 box finds both; `sticking_reset` again when, the motion sticking, the"
            " axis values moved by their last bits (a relative k 1e-15, k = 1, 2, 3, 5, 8, 13, 21, 34, and 1e-13,"
            " 1e-11, both signs) give both; `old_last_bits`, with --old-gallop, the old binary at the design moved"
            " the same way gives the new class where at the exact design (the old row) it gave the old one (the"
            " old release's class was decided by the last bits too); `neither`,"
            " anything else: a bug to find."
            " `tools/plot reclassified --help` says why these releases are enough.", ""]


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("names", nargs="*", help="map names under --old-dir/--new-dir (NAME.csv; friction/speed_feet)")
    p.add_argument("--pair", nargs=2, action="append", metavar=("OLD", "NEW"), help="an old and a new CSV of one map")
    p.add_argument("--old-dir", help="folder of the old CSVs")
    p.add_argument("--new-dir", help="folder of the new CSVs")
    p.add_argument("--studies", default=os.path.join(ROOT, "studies"), help="the study files' folder")
    p.add_argument("--gallop", default=None, help="the binary (default: $GALLOP, else build/gallop)")
    p.add_argument("--old-gallop", default=None,
                   help="the binary that made the old CSVs: a point no other kind explains is then moved by its last"
                        " bits with it too (kind old_last_bits)")
    p.add_argument("--threads", type=int, default=2, help="gallop processes at a time (default 2)")
    p.add_argument("--max-points", type=int, default=None, help="audit only the first N reclassified points per map")
    p.add_argument("--no-census", action="store_true", help="shares and transitions only (no gallop runs)")
    p.add_argument("--out", default="", help="the Markdown file (default: standard output)")
    a = p.parse_args(argv)
    try:
        maps = maps_of(a, p)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    exe = None
    if not a.no_census:
        exe = a.gallop or find_gallop()
        if not exe or not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
            rd.fail(PROG, f"--gallop {exe or os.path.join(ROOT, 'build', 'gallop')}: not an executable (build it)")
    if a.old_gallop and not (os.path.isfile(a.old_gallop) and os.access(a.old_gallop, os.X_OK)):
        rd.fail(PROG, f"--old-gallop {a.old_gallop}: not an executable")
    lines = header(argv, exe)
    for m in maps:
        start = time.monotonic()
        records = None if a.no_census else audit_map(exe, m, a.threads, a.max_points, a.old_gallop)
        seconds = time.monotonic() - start
        print(f"{PROG}: {m.name}: {len(m.reclassified())} reclassified, audited in {seconds:.1f} s", file=sys.stderr)
        lines += map_section(m, records, seconds, a.max_points is None or a.max_points >= len(m.reclassified()))
        if a.out:  # each map's section as soon as it is done (a long run stopped keeps what it did)
            rd.write_text(a.out, "\n".join(lines))
    if not a.out:
        rd.write_text(a.out, "\n".join(lines))
    return 0
