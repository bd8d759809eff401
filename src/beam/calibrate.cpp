#include "gallop/beam/calibrate.hpp"

#include <cmath>
#include <cstdio>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"

namespace gallop {
namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The amplitudes of feet placed at fractions f of the length (the other keys kept).
std::vector<double> amplitudes_at(const Design& design, std::vector<double> fractions) {
  Design d = design;
  d.feet.fractions = std::move(fractions);
  d.feet.count = static_cast<int>(d.feet.fractions.size());  // probes, one or two
  const BeamResponse r = analyze(d);
  std::vector<double> out;
  for (const FootMotion& f : r.plant.feet) out.push_back(f.amplitude_m);
  return out;
}

}  // namespace

const char* amplitude_target_names() { return "feet.amplitude, feet.amplitude[i], end.amplitude, centre.amplitude"; }

AmplitudeTarget parse_amplitude_target(const std::string& quantity, double metres) {
  AmplitudeTarget t;
  t.name = quantity;
  t.metres = metres;
  if (quantity == "feet.amplitude") t.where = AmplitudeTarget::Where::feet;
  else if (quantity == "end.amplitude") t.where = AmplitudeTarget::Where::ends;
  else if (quantity == "centre.amplitude" || quantity == "center.amplitude") t.where = AmplitudeTarget::Where::centre;
  else if (quantity == "feet.amplitude[0]" || quantity == "feet.amplitude[1]") {
    t.where = AmplitudeTarget::Where::foot;
    t.foot = quantity[15] - '0';
  } else {
    throw InputError("--target " + quantity, std::string("not a measurable amplitude; one of ") + amplitude_target_names());
  }
  if (!(metres > 0 && metres <= 1.0))
    throw InputError("--target " + quantity, short_number(metres) + " m is out of range: must be > 0 and <= 1 m");
  return t;
}

double measured_amplitude(const Design& design, const AmplitudeTarget& target) {
  if (design.model.kind != ModelKind::crawler)
    throw InputError("model.kind", "calibration measures the crawler's beam (model.kind=crawler)");
  switch (target.where) {
    case AmplitudeTarget::Where::ends: {
      const std::vector<double> a = amplitudes_at(design, {0.0, 1.0});
      return 0.5 * (a[0] + a[1]);
    }
    case AmplitudeTarget::Where::centre: return amplitudes_at(design, {0.5})[0];
    case AmplitudeTarget::Where::feet:
    case AmplitudeTarget::Where::foot: {
      const BeamResponse r = analyze(design);
      const auto& feet = r.plant.feet;
      if (target.where == AmplitudeTarget::Where::foot) {
        if (target.foot >= static_cast<int>(feet.size()))
          throw InputError("--target " + target.name, "the design has " + std::to_string(feet.size()) + " foot");
        return feet[static_cast<std::size_t>(target.foot)].amplitude_m;
      }
      double sum = 0;
      for (const FootMotion& f : feet) sum += f.amplitude_m;
      return sum / static_cast<double>(feet.size());
    }
  }
  return 0;
}

Calibration calibrate_amplitude(const Design& base, const AmplitudeTarget& target, const std::string& adjust) {
  Calibration c;
  c.key = adjust;
  c.design = base;
  const std::string culprit = "--target " + target.name + "=" + short_number(target.metres);
  auto amplitude = [&](const Design& d) {
    ++c.evaluations;
    return measured_amplitude(d, target);
  };
  if (adjust == "drive.amplitude_scale") {
    c.previous = base.drive.amplitude_scale;
    // Linear in the scale: one analysis at scale 1 gives it.
    Design unit = base;
    unit.drive.amplitude_scale = 1;
    const double a1 = amplitude(unit);
    if (!(a1 > 0))
      throw InputError(culprit, "unreachable: the beam does not move at this drive (drive.voltage=" +
                                    short_number(base.drive.voltage) + " V)");
    const double scale = target.metres / a1;
    if (!(scale <= 1e3))
      throw InputError(culprit, "unreachable by drive.amplitude_scale: it would need " + short_number(scale) +
                                    ", beyond its range [0, 1e3] (amplitude " + short_number(a1) + " m at scale 1)");
    c.design.drive.amplitude_scale = scale;
  } else if (adjust == "damping.zeta" || adjust == "damping.added_zeta") {
    // The amplitude at the drive falls as the total damping zeta + added_zeta grows (the
    // resonant term ~ 1/zeta): solve the total in log, from the design's, stepping by
    // factors of 2 until the target is bracketed (within the key's range, and while the
    // beam stays linear: damping so small that a foot would swing beyond the stator is
    // refused by analyze()), then bisecting. added_zeta cannot go below 0, so its total
    // cannot go below zeta.
    const bool added = adjust == "damping.added_zeta";
    c.previous = added ? base.damping.added_zeta : base.damping.zeta;
    const double other = added ? base.damping.zeta : base.damping.added_zeta;  // held
    Design d = base;
    auto set_total = [&](Design& x, double total) {
      (added ? x.damping.added_zeta : x.damping.zeta) = added ? std::max(0.0, total - other) : total - other;
    };
    auto at = [&](double log_total) {
      set_total(d, std::exp(log_total));
      return amplitude(d);
    };
    const double log_min = std::log(added ? other : other + 1e-9), log_max = std::log(0.999), step = std::log(2.0);
    double lo = std::log(base.damping.total()), hi = lo;
    double a = at(lo);
    const double a_start = a;
    auto unreachable = [&](double a_end, double total_end) {
      return InputError(culprit, "unreachable by " + adjust + ": from a total damping " +
                                     short_number(base.damping.total()) + " (" + short_number(a_start) + " m) to " +
                                     short_number(total_end) + " (" + short_number(a_end) +
                                     " m) the amplitude does not reach it (adjust drive.amplitude_scale instead)");
    };
    if (a > target.metres) {  // more damping
      while (a > target.metres) {
        lo = hi;
        if (hi >= log_max) throw unreachable(a, std::exp(hi));
        hi = std::min(hi + step, log_max);
        a = at(hi);
      }
    } else {  // less damping
      while (a < target.metres) {
        hi = lo;
        if (lo <= log_min) throw unreachable(a, std::exp(lo));
        const double next = std::max(lo - step, log_min);
        try {
          a = at(next);
        } catch (const InputError&) {
          throw unreachable(a, std::exp(lo));  // the beam would leave linear theory first
        }
        lo = next;
      }
    }
    for (int i = 0; i < 200 && hi - lo > 1e-11; ++i) {
      const double mid = 0.5 * (lo + hi);
      (at(mid) > target.metres ? lo : hi) = mid;
    }
    set_total(c.design, std::exp(0.5 * (lo + hi)));
  } else {
    throw InputError("--adjust " + adjust, "must be damping.added_zeta, drive.amplitude_scale or damping.zeta");
  }
  c.value = adjust == "damping.zeta"         ? c.design.damping.zeta
            : adjust == "damping.added_zeta" ? c.design.damping.added_zeta
                                             : c.design.drive.amplitude_scale;
  c.amplitude_m = amplitude(c.design);
  c.response = analyze(c.design);
  return c;
}

}  // namespace gallop
