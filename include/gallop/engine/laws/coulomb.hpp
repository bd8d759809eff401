#pragma once
// Coulomb's law at the feet in persistent contact (model.md s.7): at one instant, which
// foot grips and which way the others slide. The one grip decision of every engine; the
// engine supplies the numbers (slips, the tips' relative acceleration) and evaluates the
// friction cone in its own representation (closed-form arcs, or values on a dense output).
//
// The rule: a slip |s| > tolerance slides its way; a foot at zero slip keeps a direction
// it was given (it just broke away or reversed), else grips if its cone holds, else
// slides the way the missing force points. One foot grips at a time (two tips that move
// apart cannot both); feet whose tips move alike grip together on their joint cone. With
// both feet at zero slip the first whose cone holds grips, the other sliding the way the
// tips part. Ties (a zero parting, a margin exactly zero on its failing side) go forward.
#include <array>
#include <cstdint>

#include "gallop/engine/event.hpp"

namespace gallop {

// Each foot's slip state: +1 sliding forward (s > 0), -1 backward, 0 gripping (or not yet
// given a direction at zero slip).
using SlipPattern = std::array<std::int8_t, max_feet>;

// A friction cone's two margins, mu N + F >= 0 and mu N - F >= 0 (F: the tangential
// force the gripping feet need, N: their normal force). Both hold: the feet grip.
struct ConeVerdict {
  bool plus_holds = false, minus_holds = false;
  bool holds() const { return plus_holds && minus_holds; }
  // The way the feet slide when the cone does not hold: backward when mu N - F fails
  // (the missing force points forward, the body lags the tip), else forward.
  std::int8_t slide() const { return minus_holds ? std::int8_t{1} : std::int8_t{-1}; }
  // Both margins fail (mu N < 0 under the assumed sliding): no consistent grip (Painleve).
  bool ill_posed() const { return !plus_holds && !minus_holds; }
};
// The verdict from values: `force` F and `cap` mu N in the same unit (N, or per unit mass).
ConeVerdict cone_verdict(double force, double cap);

// The cone of gripping foot g (with a same-tips partner also at 0 in `pattern`, their joint
// cone), the other feet sliding as `pattern` says. A non-owning callable reference.
class ConeQuery {
 public:
  template <class F>
  ConeQuery(const F& f) : object_(&f), call_([](const void* o, int g, const SlipPattern& p) {
                            return (*static_cast<const F*>(o))(g, p);
                          }) {}
  ConeVerdict operator()(int g, const SlipPattern& pattern) const { return call_(object_, g, pattern); }

 private:
  const void* object_;
  ConeVerdict (*call_)(const void*, int, const SlipPattern&);
};

// What an engine knows at the stuck feet at one instant.
struct ContactSlips {
  int feet = 1;
  unsigned stuck = 0;                   // bit i: foot i in persistent contact
  std::array<double, max_feet> slip{};  // s_i = X' + h_i', the engine's velocity unit
  // d/dt (s_1 - s_0) = h_1'' - h_0'' (two feet): the way foot 1's slip leaves zero while
  // foot 0 grips (foot 0's while 1 grips: the opposite)
  double parting = 0;
  bool same_tips = false;  // the tips move alike: two feet at zero slip grip together
};

struct CoulombDecision {
  int grip = -1;           // the (first) gripping foot, -1 none
  bool ill_posed = false;  // a cone failed both ways (ConeVerdict::ill_posed)
};

class CoulombLaw {
 public:
  // slip_tolerance: a slip velocity this small (the engine's unit) is zero.
  explicit CoulombLaw(double slip_tolerance) : tolerance_(slip_tolerance) {}
  double tolerance() const { return tolerance_; }
  bool zero_slip(double s) const;
  // The direction of a clear slip s (+1 or -1).
  static std::int8_t direction(double s) { return s > 0 ? std::int8_t{1} : std::int8_t{-1}; }
  // The way foot j's slip leaves zero while foot g grips (two feet), from `parting`.
  static std::int8_t parting_direction(double parting, int j);

  // Decide the stuck feet's entries of `pattern` (the directions kept from before on
  // input; the other feet's entries are left alone).
  CoulombDecision decide(const ContactSlips& at, SlipPattern& pattern, ConeQuery cone) const;

 private:
  double tolerance_;
};

}  // namespace gallop
