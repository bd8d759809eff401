#pragma once
// The plants the engine tests run on, built by the production factory (analyze) from a
// design: the bodies and feet the tests drive are the ones simulate() runs.
#include "gallop/beam/beam.hpp"
#include "gallop/beam/plant.hpp"
#include "gallop/design/design.hpp"
#include "gallop/design/design_keys.hpp"
#include "table_limit.hpp"

namespace gallop::test {

// The bouncing ball (table limit, model.md s.4): one foot, lever 0, moving as
// u = A sin(omega t + pi) = -s(t) under a ball of `mass_kg` on a table s = A sin(omega t)
// at `hz`, Gamma = A omega^2 / g.
inline Plant table_plant(double gamma, double hz, double mass_kg) {
  Design d = table_design(gamma, 0.5, hz);
  set_key(d, "table.mass", text_of(mass_kg));
  validate(d);
  return analyze(d).plant;
}

// The nominal crawler (model.md s.1-2: steel stator with its PZT patch, feet either side
// of the mode-1 node in antiphase, 30.5 kHz), its feet's amplitudes scaled by
// `amplitude_scale` (drive.amplitude_scale; 1: Gamma ~ 1e4).
inline Plant crawler_plant(double amplitude_scale = 1.0) {
  Design d;
  set_key(d, "drive.amplitude_scale", text_of(amplitude_scale));
  validate(d);
  return analyze(d).plant;
}

// The same with foot 0's peak acceleration gamma0 g (foot 1's in the nominal proportion).
inline Plant crawler_plant_at_gamma(double gamma0) { return crawler_plant(gamma0 / crawler_plant().feet[0].gamma); }

}  // namespace gallop::test
