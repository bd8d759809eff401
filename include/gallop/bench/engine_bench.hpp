#pragma once
// Engine benchmarks behind `gallop bench`: impacts per second of the event-driven
// engine on the nominal crawler, its speed ratio against the Odeint integrator of
// the same equations at matched event accuracy, and the drive periods per second of
// the compliant-contact engine, measured in one run.
#include <cstdint>

#include "gallop/design/design.hpp"

namespace gallop {

struct EngineRate {
  std::int64_t impacts = 0;
  std::int64_t events = 0;
  double seconds = 0;
  double impacts_per_second() const { return seconds > 0 ? impacts / seconds : 0; }
};

// Runs the rigid event-driven engine on `design` (its plant, restitution and
// pitch flag) for about `min_seconds` of wall time and at least `min_impacts` impacts.
EngineRate measure_engine_rate(const Design& design, std::int64_t min_impacts, double min_seconds);

struct OdeintComparison {
  EngineRate engine;    // the event-driven engine over the same events
  EngineRate odeint;    // the Odeint integrator
  std::int64_t compared_events = 0;
  double max_time_error_periods = 0;  // largest |t_engine - t_odeint| over the compared events
  double max_velocity_error = 0;      // largest relative difference of impact velocities
  double ratio() const {
    return odeint.impacts_per_second() > 0 ? engine.impacts_per_second() / odeint.impacts_per_second() : 0;
  }
};

// `events` events of `design`'s trajectory, each integrated by both from the engine's
// state at the previous event: their agreement (the matched accuracy) and each one's
// impacts per second on the same flights.
OdeintComparison compare_with_odeint(const Design& design, std::int64_t events);

struct CompliantRate {
  double periods = 0;        // drive periods simulated
  double seconds = 0;        // wall time
  std::int64_t onsets = 0;   // contact onsets (the compliant engine's impacts)
  std::int64_t runs = 0;     // releases from design.init simulated
  double periods_per_second() const { return seconds > 0 ? periods / seconds : 0; }
};

// The compliant engine (contact.model forced to compliant; floor, restitution and pitch
// from `design`) on `design`'s crawler, released from design.init and run for
// `periods_per_run` drive periods, again and again until `min_seconds` of wall time
// have passed. The steady-state skip is off, so every period is integrated.
CompliantRate measure_compliant_rate(const Design& design, double min_seconds, std::int64_t periods_per_run = 2000);

}  // namespace gallop
