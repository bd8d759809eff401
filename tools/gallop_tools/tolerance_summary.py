"""The robust points of a [tolerance] sweep's rows (standard library only): the relative
speed range of a point over its perturbed designs, the fastest point and the fastest
robust one. `tools/plot tolerance` marks them; check-readme-numbers checks results/README.md's."""
import math

from .readers import to_float as number


def relative_range(r):
    """(max - min) / |speed| of a row (NaN without a speed; inf at speed 0 with a range)."""
    s, lo, hi = number(r["speed_m_s"]), number(r["tolerance_speed_min_m_s"]), number(r["tolerance_speed_max_m_s"])
    if math.isnan(s) or math.isnan(lo) or math.isnan(hi):
        return math.nan
    if s == 0:
        return 0.0 if hi == lo else math.inf
    return (hi - lo) / abs(s)


def fastest(rows, robust=None):
    """The row of the largest |speed| (robust: among those whose relative range is at most
    `robust`), None when there is none."""
    best = None
    for r in rows:
        s = number(r["speed_m_s"])
        if math.isnan(s) or (robust is not None and not relative_range(r) <= robust):
            continue
        if best is None or abs(s) > abs(number(best["speed_m_s"])):
            best = r
    return best


def point_summary(row, axes):
    """A row as a dict for --describe and the README check: axes, speed, range, kept share."""
    if row is None:
        return None
    out = {k: number(row[k]) for k in axes}
    out.update({"speed_m_s": number(row["speed_m_s"]), "min_m_s": number(row["tolerance_speed_min_m_s"]),
                "max_m_s": number(row["tolerance_speed_max_m_s"]), "relative_range": relative_range(row),
                "class": row["class"], "class_kept": number(row["tolerance_class_kept"])})
    return out


def speed_text(v):
    """A speed for the READMEs: signed, 4 decimals, a stall (below 5e-5 m/s) as 0.0000."""
    return "0.0000" if abs(v) < 5e-5 else f"{v:+.4f}"


def placement_text(row, keys=("feet.positions[0]", "feet.positions[1]")):
    """'5.5 / 21.0 mm at -0.0959 m/s (range -0.0990 to -0.0860 m/s, 14 %; chaotic, class kept by 6 of 6 designs)'."""
    where = " / ".join(f"{1e3 * number(row[k]):.1f}" for k in keys)
    kept = round(number(row["tolerance_class_kept"]) * number(row["tolerance_designs"]))
    return (f"{where} mm at {speed_text(number(row['speed_m_s']))} m/s (range "
            f"{speed_text(number(row['tolerance_speed_min_m_s']))} to {speed_text(number(row['tolerance_speed_max_m_s']))}"
            f" m/s, {100 * relative_range(row):.0f} %; {row['class']}, class kept by {kept} of "
            f"{number(row['tolerance_designs']):.0f} designs)")
