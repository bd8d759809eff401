#pragma once
// The state of the rigid body and the events the contact engines report to observers.
#include <array>
#include <limits>
#include <cstdint>

#include "gallop/motion/sim_time.hpp"

namespace gallop {

inline constexpr int max_feet = 2;

struct BodyState {
  double height = 0;      // Y: height of the undeformed body above its resting position, m
  double velocity = 0;    // Y', m/s
  double pitch = 0;       // theta, rad (stays 0 in heave-only runs)
  double pitch_rate = 0;  // theta', rad/s
  // Surge (model.md s.7): X, the body's horizontal position along the stator's +x from
  // where it started, and X'. Driven by friction only; without friction X' is constant.
  double surge = 0;           // m
  double surge_velocity = 0;  // m/s
};

enum class FootContact : std::uint8_t { free, stuck };

struct State {
  SimTime time;
  BodyState body;
  std::array<FootContact, max_feet> contact{FootContact::free, FootContact::free};
  // Compliant contact only (compliant_engine.hpp): a foot indenting the floor is `stuck`,
  // and this is the approach speed v0 of its current contact, m/s (0 when free).
  std::array<double, max_feet> approach_speed{};
  // Friction (rigid engine), for a foot in persistent contact: +1 / -1 while it slides
  // forward / backward (slip velocity X' + the tip's horizontal velocity), 0 while it
  // grips (no slip). 0 for a free foot.
  std::array<std::int8_t, max_feet> slip{};
  // Compliant contact with the Mindlin spring: each indenting foot's elastic tangential
  // displacement (the tip against its contact patch, m; the force on the body is
  // -k_t times it); `slip` 0 while it holds elastically, +1 / -1 while it slides. 0 when free.
  std::array<double, max_feet> tangential_displacement{};
};

enum class EventKind : std::uint8_t {
  impact,    // Newton impact: relative velocity reversed and scaled by the restitution
  stick,     // a foot enters persistent contact (chatter accumulated, or a zero-velocity landing)
  liftoff,   // a stuck foot's normal force reached zero
  horizon,   // the run reached the requested end time (not a physical event)
  checkpoint,  // run(): RunLimits::checkpoint_periods passed without an event (not physical)
};
inline const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::impact: return "impact";
    case EventKind::stick: return "stick";
    case EventKind::liftoff: return "liftoff";
    case EventKind::horizon: return "horizon";
    case EventKind::checkpoint: return "checkpoint";
  }
  return "?";
}

struct Event {
  SimTime time;
  int foot = -1;                    // which foot (0-based); -1 for horizon
  EventKind kind = EventKind::horizon;
  double velocity_before = 0;       // gap rate g_i' just before (negative when approaching)
  double velocity_after = 0;        // gap rate just after
  bool simultaneous = false;        // both feet struck together (two-contact impact)
  int chatter_impacts = 0;          // impacts summed analytically into a `stick` event
  // A horizon event where the engine gave up before the time bound: its per-advance step
  // budget ran out (a compliant run that cannot reach an event or settle). run() ends
  // with RunEnd::step_limit.
  bool step_limit = false;
  // Every foot's gap rate just before the event, and the impulse each foot took
  // (N s; rigid engines: non-zero only at impacts, for the feet of the contact problem;
  // compliant engine: each foot's contact force integrated since the previous event).
  std::array<double, max_feet> rate_before{};
  std::array<double, max_feet> impulse{};
  // Compliant engine: each foot's largest contact force since the previous event, N.
  std::array<double, max_feet> peak_force{};
  // Compliant engine, since the previous event: each foot's indentation of the floor
  // integrated over time (m s), and the body's highest point (m; NaN from the rigid
  // engines, whose flights the observer solves in closed form).
  std::array<double, max_feet> indentation_time{};
  // Rigid engine with friction, since the previous event: the time each foot spent in
  // persistent contact sliding on the floor, s (the rest of its contact time it gripped).
  std::array<double, max_feet> slip_time{};
  double max_height = std::numeric_limits<double>::quiet_NaN();
  // Rigid engine with coupled friction (heave + pitch, ContactSystem::coupled), since the
  // previous event: each foot's persistent-contact normal force integrated over time (N s)
  // and its peak (in peak_force), and the largest |theta| (rad; NaN from the other
  // engines). The forces there depend on the slip pattern, which changes inside the
  // interval; the other rigid runs' observers take them from ContactSystem::stuck_forces.
  std::array<double, max_feet> sustained_impulse{};
  double max_pitch = std::numeric_limits<double>::quiet_NaN();
  State state;                      // the state just after the event
};

}  // namespace gallop
