#pragma once
// One CompliantEngine::advance(): the caller's state made dimensionless, the contact set
// and local time origin, the surge, the quantities reported with the event and the
// tangents, and the event that ends it (emit). The engine dispatches over its phases:
// consistency at the state's own time, flight (closed form), contact (integrated).
#include <optional>

#include "gallop/engine/compliant_engine.hpp"
#include "rhs.hpp"
#include "surge.hpp"
#include "tangent.hpp"

namespace gallop::compliant {

struct Advance {
  const K& k;
  const CompliantOptions& o;
  State& state;
  const SimTime& horizon;
  CarriedTangent* tangent;
  const double L, w_unit;
  const double force_unit, impulse_unit;  // N, N s

  Vec x{};                    // the dimensionless state at the start
  bool on[max_feet] = {};     // the feet indenting the floor
  double w[max_feet] = {};    // their dimensionless approach speeds
  SimTime anchor;             // local time 0
  Segment seg;                // the feet's motion from anchor, the contact set
  double t_h = 0;             // the horizon in local time
  bool friction = false;      // the surge rides as a passenger (rigid tangential); X' constant without friction or in flight
  SurgeTracker surge;
  // Mindlin (k.mindlin): the surge and the springs are in x; each indenting foot holds (0)
  // or slides (+1 / -1), and a margin that starts at zero is not an event until it rises.
  std::int8_t slide[max_feet] = {};
  bool fresh[max_feet] = {};
  bool on_at_start[max_feet] = {};
  double peak[max_feet] = {};  // the largest force since the previous event

  // Reported, not integrated: the body's highest point and each foot's indentation
  // integrated over local time since the previous event, by the trapezoid rule over the
  // dense-output samples (and the period boundaries, where a steady skip extrapolates
  // them as it does the impulses).
  double top = 0, top_period = 0, top_window = 0;
  double sunk[max_feet] = {}, sunk_at_period[max_feet] = {}, sunk_prev_period[max_feet] = {},
         sunk_window[max_feet] = {};
  double sample_t = 0, sample_d[max_feet] = {};

  TangentCarry tan;

  Advance(const K& k, const CompliantOptions& o, State& state, const SimTime& horizon, CarriedTangent* tangent);
  Advance(const Advance&) = delete;
  Advance& operator=(const Advance&) = delete;

  double indentation(const Vec& xt, int i, double sn, double cs) const {
    return on[i] ? std::max(0.0, -gap_of(k, seg, xt, i, sn, cs)) : 0.0;
  }
  void sample_to(double t, const Vec& xt, double sn, double cs) {
    top = std::max(top, xt[iY]);
    top_period = std::max(top_period, xt[iY]);
    for (int i = 0; i < k.feet; ++i) {
      const double d = indentation(xt, i, sn, cs);
      if (t > sample_t) sunk[i] += 0.5 * (sample_d[i] + d) * (t - sample_t);
      sample_d[i] = d;
    }
    sample_t = std::max(sample_t, t);
  }
  bool any_on() const;

  // The event at local time t with dimensionless state xe; updates `state` (and the
  // caller's tangent) to just after it.
  Event emit(EventKind kind, int foot, double t, const Vec& xe);
  // 1. A state inconsistent at its own time: the event that resolves it, at that time.
  std::optional<Event> resolve_inconsistency();
  // 2. Flight: the first onset, or the horizon, in closed form.
  Event flight();

 private:
  void store_state(EventKind kind, double t, const Vec& xe, double sn, double cs, Event& ev);
};

// 3. Contact: integrate while a foot indents the floor (contact_phase.cpp).
Event integrate_contact(Advance& a);

}  // namespace gallop::compliant
