#pragma once
// Poincare sections (model.md s.5). The impact map is SectionPoint (classify.hpp): one
// point per impact, chatter-to-stick and lift-off. This header adds the stroboscopic
// section: the body state (Y, Y', theta, theta') once per drive period, at a chosen
// phase, as an observer of any engine's event stream.
//
// It is exact: between two events the body is in free flight (closed form,
// Y'' = -g, theta'' = 0) or in a fixed contact configuration; in the latter case the
// state at the section time comes from the engine itself, advanced from the previous
// event's state with the section time as its horizon (nothing happens before the next
// event, so the engine stops there with the state at that time, in its own closed form
// or integration).
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/event.hpp"

namespace gallop {

struct StrobePoint {
  std::int64_t cycle = 0;  // the drive period (the section time is cycle + phase)
  BodyState body;
  std::array<FootContact, max_feet> contact{FootContact::free, FootContact::free};
};

template <ContactEngine Engine>
class StroboscopicSection {
 public:
  // `phase` in [0, 2 pi); points at times in [initial, end of run), at most max_points
  // of them (the rest are counted but not kept), from cycle `first_cycle` on.
  StroboscopicSection(const Engine& engine, const State& initial, double phase, std::size_t max_points = 1'000'000,
                      std::int64_t first_cycle = 0)
      : engine_(&engine), previous_(initial), phase_(phase), max_points_(max_points), first_cycle_(first_cycle) {}

  // Feed every event of the run in order; always returns true (usable inside run()).
  bool operator()(const Event& ev) {
    record_until(ev.time);
    previous_ = ev.state;
    return true;
  }

  const std::vector<StrobePoint>& points() const { return points_; }
  std::int64_t crossings() const { return crossings_; }  // every section time seen, kept or not

 private:
  void record_until(const SimTime& end) {
    const State& p = previous_;
    std::int64_t c = p.time.phase <= phase_ ? p.time.cycle : p.time.cycle + 1;
    c = std::max(c, first_cycle_);
    bool all_free = true;
    for (FootContact f : p.contact) all_free = all_free && f == FootContact::free;
    const double omega = engine_->system().omega, g = engine_->system().gravity;
    for (;; ++c) {
      const SimTime t{c, phase_};
      if (!(t < end)) break;
      if (points_.size() >= max_points_) {  // full: count the rest without visiting them
        crossings_ += end.cycle - c + (end.phase > phase_ ? 1 : 0);
        break;
      }
      ++crossings_;
      StrobePoint sp;
      sp.cycle = c;
      if (all_free) {
        const double dt = t.seconds_since(p.time, omega);
        sp.body = p.body;
        sp.body.height = p.body.height + dt * (p.body.velocity - 0.5 * g * dt);
        sp.body.velocity = p.body.velocity - g * dt;
        sp.body.pitch = p.body.pitch + dt * p.body.pitch_rate;
        sp.contact = p.contact;
      } else {
        State s = p;
        engine_->advance(s, t);
        sp.body = s.body;
        sp.contact = s.contact;
      }
      points_.push_back(sp);
    }
  }

  const Engine* engine_;
  State previous_;
  double phase_;
  std::size_t max_points_;
  std::int64_t first_cycle_;
  std::int64_t crossings_ = 0;
  std::vector<StrobePoint> points_;
};

}  // namespace gallop
