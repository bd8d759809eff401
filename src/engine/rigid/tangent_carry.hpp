#pragma once
// Internal to the rigid engine: coupled friction's tangent vectors (carried_tangent.hpp,
// X' in the surge row), mapped through each sub-interval from the states before and after
// it, so that the engine itself is the same code with or without them
// (docs/rigid_engine.md: the saltations).
#include "gallop/engine/carried_tangent.hpp"
#include "modes.hpp"

namespace gallop::rigid {

// Carry `tangent` through one sub-interval of advance_once: from `before` to the event
// `ev`, the state `after` just after it (`friction_event`: a slip zero or a grip's end).
void carry(const Konst& k, const State& before, const Event& ev, const State& after, bool friction_event,
           CarriedTangent& tangent);

}  // namespace gallop::rigid
