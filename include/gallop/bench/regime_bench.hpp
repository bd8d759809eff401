#pragma once
// `gallop bench`'s regimes: the engine, the whole simulate() (classification and
// Lyapunov exponents included) and a peer integrator, in impacts per second on the same
// designs, measured in one run. The regimes are the table limit at Gamma = 1.2 (e = 0.3:
// chatter and sticking), 1.4, 10, 1e3 and 1e4 (e = 0.5; 50 Hz, released 1 nm up at
// 0.1 m/s) and the nominal crawler, heave-only and heave + pitch.
//
// The peer is the lab-frame Boost.Odeint integrator of the same hybrid system
// (OdeintRigid with the feet in closed form, so only the body is integrated: dense-output
// Dormand-Prince 5(4) at rtol = atol = 1e-10 of the foot amplitude, steps of at most a
// twentieth of a period, gap sign checks at 3 samples a step localised by Brent's
// method, sticking, and a chatter tail cut below 1e-5 A omega). It runs event by event
// from the engine's own states, so the two are compared on the same flights (chaotic
// regimes cannot be compared as whole trajectories).
#include <cstdint>
#include <string>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop {

struct BenchRegime {
  std::string name;
  Design design;
};
std::vector<BenchRegime> bench_regimes();

struct RegimeRate {
  std::string name;
  double engine_impacts_per_second = 0;    // events to a null observer
  // simulate(): summary, classification, Lyapunov, Floquet, every event integrated
  // (SimulateOptions::replay_periodic off: the rate of the physics, comparable across releases)
  double simulate_impacts_per_second = 0;
  // The same runs as a user gets them: a confirmed stable periodic orbit replayed
  // (pattern_replay.hpp), and the share of their events that were replayed.
  double simulate_replaying_impacts_per_second = 0;
  double replayed_share = 0;
  double peer_impacts_per_second = 0;
  double peer_ratio = 0;                   // engine / peer
  std::int64_t compared_events = 0;        // events both found alike (kind, foot)
  double max_phase_error_rad = 0;          // largest |t_engine - t_peer| omega over them
  double max_velocity_error_relative = 0;  // largest relative difference of the impact velocities
};

// About `seconds` of wall time for each of the three measurements.
RegimeRate measure_regime(const BenchRegime& regime, double seconds);

}  // namespace gallop
