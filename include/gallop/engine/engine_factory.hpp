#pragma once
// The one mapping from a design (and its beam response) to the contact engine that
// simulates it: simulate, orbit, bench and the tests all build their engines here.
//
//   model.pitch (crawler only), contact.restitution  -> ContactSystem
//   contact.model = rigid                            -> RigidEngine (default resolution)
//   contact.model = compliant, floor / stiffness     -> CompliantEngine
#include <variant>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/contact_system.hpp"
#include "gallop/engine/engine_concept.hpp"
#include "gallop/engine/rigid_engine.hpp"

namespace gallop {

// Heave + pitch is a crawler's option; the table limit is heave-only.
bool pitch_of(const Design& design);
ContactSystem contact_system(const Design& design, const BeamResponse& beam);
// The floor: Hertz constant from contact.stiffness, or from feet.radius and the floor.
CompliantOptions compliant_options(const Design& design);

using Engine = std::variant<RigidEngine, CompliantEngine>;
// The engine design.contact.model asks for; use with std::visit.
Engine make_engine(const Design& design, const BeamResponse& beam);
RigidEngine make_rigid_engine(const Design& design, const BeamResponse& beam);

// The release state design.init asks for, at t = 0 (init.pitch and init.pitch_rate with
// pitch only). Throws InputError("init.height") when it puts a foot below the floor.
State initial_state(const Design& design, const ContactSystem& system);

static_assert(LinearisableEngine<RigidEngine>);
static_assert(ContactEngine<CompliantEngine> && !LinearisableEngine<CompliantEngine>);

}  // namespace gallop
