#pragma once
// The grazing margin of a periodic orbit (model.md s.9): the smallest gap any free foot
// reaches strictly inside a flight of the orbit, at an interior minimum of that gap
// (gap' = 0, gap'' > 0). It is zero where the orbit grazes (a foot touches the floor with
// zero relative velocity between two impacts, so the impact sequence changes there) and
// smooth in the section point and the parameters near such a point, which makes it the
// test function the two-parameter continuation follows for a grazing curve.
// Flights with a stuck foot are skipped (their gaps are held at zero). Method:
// docs/methods.md, "Flight clearance".
#include <cstdint>
#include <limits>

#include "gallop/analysis/periodic_orbit.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/rigid_engine.hpp"

namespace gallop {

struct Clearance {
  bool ok = false;  // the orbit ran through its impacts
  // The smallest interior minimum of a free foot's gap, in units of g / omega^2
  // (the table limit's heights); +infinity when no foot comes within reach inside a flight.
  double gap = std::numeric_limits<double>::infinity();
  int foot = -1;    // whose gap it is
};

// Over the `impacts` impacts that follow the section point z of `foot`.
template <ContactEngine Engine>
Clearance flight_clearance(const Engine& engine, const TangentModel& model, int foot, const SectionState& z,
                           int impacts, std::int64_t max_events = 100000);

extern template Clearance flight_clearance(const RigidEngine&, const TangentModel&, int, const SectionState&, int,
                                           std::int64_t);

}  // namespace gallop
