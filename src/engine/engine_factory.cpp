#include "gallop/engine/engine_factory.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "gallop/design/design_keys.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/engine/hertz_contact.hpp"

namespace gallop {

bool pitch_of(const Design& design) { return design.model.pitch && design.model.kind == ModelKind::crawler; }

ContactSystem contact_system(const Design& design, const BeamResponse& beam) {
  // Friction acts in the model only where it is modelled (friction_modelled).
  const double mu = friction_modelled(design) ? friction_coefficient(design) : 0.0;
  ContactSystem system(beam.plant, pitch_of(design), design.contact.restitution, mu, design.load.force);
  if (!system.painleve_free) {
    char text[400];
    std::snprintf(text, sizeof text,
                  "mu = %.3g with model.pitch=true: the friction moment (tip depth %.3g m, lever %.3g m) would make a "
                  "sliding foot's normal force push it into the floor (the Painleve paradox: mu d r / I_G against "
                  "1/m + r^2 / I_G); lower friction.coefficient",
                  mu, system.depth[0], system.lever[0]);
    throw InputError("friction.coefficient", text);
  }
  return system;
}

CompliantOptions compliant_options(const Design& design) {
  CompliantOptions o;
  o.stiffness = contact_stiffness(design);
  o.mindlin = design.contact.tangential != TangentialModel::rigid && friction_modelled(design);
  o.tangential_stiffness = design.contact.tangential_stiffness;
  o.shear_modulus = contact_shear_modulus(design);
  o.foot_radius = design.feet.radius;
  return o;
}

namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Hertz's law F = K d^1.5 describes a sphere's tip pressed in by much less than its
// radius. The body's whole weight on one foot sinks it by (m g / K)^(2/3) at rest: past
// feet.radius the foot is buried and the law (and the model) does not hold; such a run
// also never settles (the body sinks for ever at any stiffness so low). Refused up front.
void check_static_indentation(const Design& design, const BeamResponse& beam, double stiffness) {
  const double weight = beam.plant.body.mass_kg * beam.plant.gravity;
  const double sink = std::pow(weight / stiffness, 2.0 / 3.0);
  if (sink <= design.feet.radius) return;
  const Design nominal;
  std::string key = !std::isnan(design.contact.stiffness) ? "contact.stiffness" : "floor.youngs_modulus";
  if (design.model.kind == ModelKind::table && design.table.mass != nominal.table.mass &&
      (std::isnan(design.contact.stiffness) ||
       std::fabs(std::log10(design.table.mass / nominal.table.mass)) >
           std::fabs(std::log10(design.contact.stiffness / contact_stiffness(nominal)))))
    key = "table.mass";
  throw InputError(key, key + "=" + get_key(design, key) + ": the body's weight (" + short_number(weight) +
                            " N) on a foot would sink it " + short_number(sink) + " m into the floor (K = " +
                            short_number(stiffness) + " N/m^1.5), beyond feet.radius " +
                            short_number(design.feet.radius) +
                            " m: outside the Hertz law's small indentation (needs K >= m g / R^1.5 = " +
                            short_number(weight / std::pow(design.feet.radius, 1.5)) + " N/m^1.5)");
}

}  // namespace

Engine make_engine(const Design& design, const BeamResponse& beam) {
  if (design.contact.model == ContactModel::compliant) {
    const CompliantOptions options = compliant_options(design);
    check_static_indentation(design, beam, options.stiffness);
    return Engine(std::in_place_type<CompliantEngine>, contact_system(design, beam), options);
  }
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
  // The gap is linear in the height: the lowest height that leaves every foot on or above
  // the floor at release is the height minus the smallest gap.
  double lowest_gap = 0;
  int lowest = -1;
  for (int i = 0; i < system.feet; ++i) {
    const double gap = system.gap(s.body, i, sp, cp);
    if (gap < lowest_gap) lowest_gap = gap, lowest = i;
  }
  if (lowest >= 0) {
    // Printed to 6 digits rounded up, so that the height it names does release.
    const double needed = design.init.height - lowest_gap;
    const double unit = std::pow(10.0, std::floor(std::log10(needed)) - 5);
    const double shown = std::ceil(needed / unit * (1 + 1e-12)) * unit;
    char text[320];
    std::snprintf(text, sizeof text,
                  "%.6g m puts foot %d %.4g um below the floor at release (its vibration at init.phase %.6g rad, "
                  "amplitude %.4g um%s): init.height must be at least %.6g m here",
                  design.init.height, lowest, -lowest_gap * 1e6, design.init.phase, system.amplitude[lowest] * 1e6,
                  system.pitch && design.init.pitch != 0 ? ", with init.pitch" : "", shown);
    throw InputError("init.height", text);
  }
  return s;
}

}  // namespace gallop
