#pragma once
// Internal to the rigid engine: Coulomb friction at the stuck feet (model.md s.7). Heave-only
// the surge follows friction.hpp over each interval; coupled (heave + pitch) the slip
// pattern selects the mode, decided by the Coulomb law (laws/coulomb.hpp) at the start of
// each interval, and slip zeros and grip ends end intervals.
#include "gallop/motion/motion.hpp"
#include "modes.hpp"

namespace gallop::rigid {

// The surge over `duration` from st.time with the feet of A stuck under forces f
// (friction.hpp). Coupled, only the sliding time is counted, except over a chatter `tail`.
void surge_over(const Konst& k, unsigned A, const Forces& f, State& st, double duration,
                std::array<double, max_feet>& slip_time, bool tail = false);
// A foot that leaves persistent contact forgets its slip.
inline void release_slip(State& st, int feet) {
  for (int i = 0; i < feet; ++i)
    if (st.contact[static_cast<std::size_t>(i)] != FootContact::stuck) st.slip[static_cast<std::size_t>(i)] = 0;
}
// Coupled: each free foot's slip direction were it stuck now (into k.slip).
void refresh_free_slips(Konst& k, const State& st, double sp, double cp);
// Coupled: the stuck feet's slip states now (st.slip and k.slip), by the Coulomb law.
void decide_slips(Konst& k, State& st, double Phi, double sp, double cp);
// Coupled: foot i's slip velocity in mode m as a Motion in tau, times `sign`.
Motion slip_motion(const Konst& k, const Mode& m, int i, double sign, double Phi0);
// Coupled: what `dt` seconds of mode m from phase Phi0 add to the event's sustained
// forces (integral and peak per stuck foot) and its largest |theta|.
void account_mode(const Konst& k, const Mode& m, double Phi0, double sp0, double cp0, double dt, double sp1,
                  double cp1, Event& ev);
// Coupled, stuck set m.stuck != 0: a slip zero or a grip's end before `best` (and T)
// ends the interval there: the state is left at it, `ev` its event; true if so.
bool friction_event_first(const Konst& k, State& st, const Mode& m, const Forces& fS, double best, double T,
                          double sp0, double cp0, Event& ev);

}  // namespace gallop::rigid
