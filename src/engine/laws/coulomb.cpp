// Coulomb's grip decision (coulomb.hpp, model.md s.7).
#include "gallop/engine/laws/coulomb.hpp"
#include "gallop/engine/foot_mask.hpp"

#include <cmath>

namespace gallop {
namespace {
}  // namespace

ConeVerdict cone_verdict(double force, double cap) { return ConeVerdict{cap + force >= 0, cap - force >= 0}; }

bool CoulombLaw::zero_slip(double s) const { return !(std::fabs(s) > tolerance_); }

std::int8_t CoulombLaw::parting_direction(double parting, int j) {
  // foot 1 leaves at the sign of h_1'' - h_0'', foot 0 at its opposite; a zero goes forward
  if (j == 1) return parting < 0 ? std::int8_t{-1} : std::int8_t{1};
  return parting > 0 ? std::int8_t{-1} : std::int8_t{1};
}

CoulombDecision CoulombLaw::decide(const ContactSlips& at, SlipPattern& pattern, ConeQuery cone) const {
  CoulombDecision out;
  unsigned zero = 0;
  for (int i = 0; i < at.feet; ++i) {
    if (!has(at.stuck, i)) continue;
    if (!zero_slip(at.slip[i])) pattern[i] = direction(at.slip[i]);
    else if (pattern[i] == 0) zero |= 1u << i;
  }
  if (zero == 0) return out;
  if (zero == 3u && at.same_tips) {  // the joint grip
    SlipPattern trial = pattern;
    trial[0] = trial[1] = 0;
    const ConeVerdict v = cone(0, trial);
    out.ill_posed = v.ill_posed();
    if (v.holds()) {
      out.grip = 0;
    } else {
      pattern[0] = pattern[1] = v.slide();
    }
    return out;
  }
  SlipPattern own = pattern;
  for (int i = 0; i < at.feet; ++i) {
    if (!has(zero, i)) continue;
    const int j = 1 - i;
    const bool pair = at.feet == 2 && has(zero, j);
    SlipPattern trial = pattern;
    trial[i] = 0;
    if (pair) trial[j] = parting_direction(at.parting, j);  // while i grips
    const ConeVerdict v = cone(i, trial);
    out.ill_posed = out.ill_posed || v.ill_posed();
    if (v.holds()) {
      pattern = trial;
      out.grip = i;
      return out;
    }
    own[i] = v.slide();
  }
  for (int i = 0; i < at.feet; ++i)
    if (has(zero, i)) pattern[i] = own[i];
  return out;
}

}  // namespace gallop
