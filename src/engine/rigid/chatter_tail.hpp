#pragma once
// Internal to the rigid engine: a chattering tail (model.md s.6). A foot that just bounced
// with a tiny rate into a gap accelerating back towards the floor bounces a geometric
// series of times (ratio e) in a finite time; the engine sums it to its accumulation
// point and reports one `stick` event with the count of impacts summed.
#include <optional>

#include "flight_search.hpp"
#include "modes.hpp"

namespace gallop::rigid {

// The tail of a rising foot of c summed, when one is summable within T seconds: the state
// left at its accumulation point and the stick event; none if no tail is summable (the
// common case, so no Event is built for it).
std::optional<Event> chatter_tail(const Konst& k, State& st, const Configuration& c, double T, double sp0,
                                  double cp0);

}  // namespace gallop::rigid
