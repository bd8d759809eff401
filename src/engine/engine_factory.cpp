#include "gallop/engine/engine_factory.hpp"

#include <cmath>
#include <string>

#include "gallop/design/errors.hpp"
#include "gallop/engine/hertz_contact.hpp"

namespace gallop {

bool pitch_of(const Design& design) { return design.model.pitch && design.model.kind == ModelKind::crawler; }

ContactSystem contact_system(const Design& design, const BeamResponse& beam) {
  return ContactSystem(beam.plant, pitch_of(design), design.contact.restitution);
}

CompliantOptions compliant_options(const Design& design) {
  CompliantOptions o;
  o.stiffness = contact_stiffness(design);
  return o;
}

Engine make_engine(const Design& design, const BeamResponse& beam) {
  if (design.contact.model == ContactModel::compliant)
    return Engine(std::in_place_type<CompliantEngine>, contact_system(design, beam), compliant_options(design));
  return Engine(std::in_place_type<RigidEngine>, contact_system(design, beam));
}

RigidEngine make_rigid_engine(const Design& design, const BeamResponse& beam) {
  return RigidEngine(contact_system(design, beam));
}

State initial_state(const Design& design, const ContactSystem& system) {
  State s;
  s.time = SimTime::from_phase(design.init.phase);
  s.body.height = design.init.height;
  s.body.velocity = design.init.velocity;
  if (system.pitch) {
    s.body.pitch = design.init.pitch;
    s.body.pitch_rate = design.init.pitch_rate;
  }
  const double sp = std::sin(s.time.phase), cp = std::cos(s.time.phase);
  for (int i = 0; i < system.feet; ++i) {
    const double gap = system.gap(s.body, i, sp, cp);
    if (gap < 0)
      throw InputError("init.height", "puts foot " + std::to_string(i) + " " + std::to_string(-gap * 1e6) +
                                          " um below the floor at release (foot amplitude " +
                                          std::to_string(system.amplitude[i] * 1e6) + " um)");
  }
  return s;
}

}  // namespace gallop
