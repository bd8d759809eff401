#pragma once
// Internal to the rigid engine: the contact problems at one instant (model.md s.3, s.6).
// Who of the feet at gap 0 and rate 0 stays stuck (acceleration level), the impacts
// (Newton's law, the two-contact LCP, with friction the impact process), and the
// projections that put the feet of a contact exactly on the floor.
#include "modes.hpp"

namespace gallop::rigid {

// Does free foot j (gap 0, rate 0) leave the floor while the feet of A stay stuck?
bool separates(const Konst& k, unsigned A, int j, double Phi);
// How long free foot j (gap 0, rate 0) keeps a positive gap acceleration, with A stuck.
double separation_time(const Konst& k, unsigned A, int j, double Phi);
// The set of the feet in C (all at gap 0 and rate 0) that stays stuck, the others separating.
unsigned stuck_set(const Konst& k, unsigned C, double Phi);
// Move the body along M^-1 J^T so that the gaps (`rates`: the gap rates) of `mask` vanish.
void project(const Konst& k, BodyState& b, unsigned mask, double sp, double cp, bool rates);
inline void snap(const Konst& k, BodyState& b, unsigned on_floor, unsigned at_rest, double sp, double cp) {
  project(k, b, on_floor, sp, cp, false);
  project(k, b, at_rest, sp, cp, true);
}
void fill_rates(const Konst& k, const BodyState& b, double sp, double cp, Event& ev);
// A change of the stuck set now (no impulse): the feet of A stick, the others of C separate.
Event change_contacts(const Konst& k, State& st, unsigned S, unsigned C, unsigned A, double sp, double cp);
// The feet of `hit` touch the floor now: the impact or sticking it resolves to.
Event resolve_contact(const Konst& k_in, State& st, unsigned hit, int primary, double sp, double cp);

}  // namespace gallop::rigid
