// The rigid engine's contact problems at one instant (contact_resolution.hpp).
#include "contact_resolution.hpp"

#include <algorithm>

#include "gallop/engine/friction_impact.hpp"
#include "gallop/engine/impact_law.hpp"
#include "stick_slip.hpp"

namespace gallop::rigid {

// Does free foot j (gap 0, rate 0) leave the floor while the feet of A stay stuck?
// Decided on the force j would carry if it stuck too (A + j), so that it is the exact
// complement of "j can stick"; on the gap acceleration when A + j cannot all stick.
bool separates(const Konst& k, unsigned A, int j, double Phi) {
  const int B = k.mode(A | bit(j));
  if (k.tab.forces[B].ok) return nonpos_now(k.tab.force_arc[B][j], Phi, k.opt.arc_phase_tolerance);
  return !nonpos_now(k.tab.accel_arc[k.mode(A)][j], Phi, k.opt.arc_phase_tolerance);
}
// How long free foot j (gap 0, rate 0) keeps a positive gap acceleration, with A stuck.
double separation_time(const Konst& k, unsigned A, int j, double Phi) {
  const double eps = k.opt.arc_phase_tolerance;
  const int B = k.mode(A | bit(j));
  if (k.tab.forces[B].ok) return time_to_positive(k.tab.force_arc[B][j], Phi, eps, k.sys.omega);
  return time_to_nonpos(k.tab.accel_arc[k.mode(A)][j], Phi, eps, k.sys.omega);
}

// Acceleration-level contact problem of the feet in C (all at gap 0 and rate 0): the
// set that stays stuck, with positive forces, while the others separate.
unsigned stuck_set(const Konst& k, unsigned C, double Phi) {
  const unsigned order[4] = {0u, 1u, 2u, 3u};
  for (unsigned A : order) {
    if ((A & ~C) != 0) continue;
    const int mA = k.mode(A);
    if (!k.tab.forces[mA].ok) continue;
    bool ok = true;
    for (int i = 0; i < k.sys.feet && ok; ++i) {
      if (has(A, i)) ok = !nonpos_now(k.tab.force_arc[mA][i], Phi, k.opt.arc_phase_tolerance);
      else if (has(C, i)) ok = separates(k, A, i, Phi);
    }
    if (ok) return A;
  }
  // Tolerance conflict (not expected): the LCP on the accelerations at this instant.
  std::array<double, max_feet> b{};
  double sp = std::sin(Phi), cp = std::cos(Phi), scale = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    Harmonic a = k.sys.free_gap_acceleration(i);
    b[i] = a.c0 + a.s * sp + a.c * cp;
    scale = std::max(scale, std::fabs(b[i]));
  }
  return solve_lcp(k.sys.delassus, b, C, lcp_relative_tolerance * scale).active & C;
}

// Move the body along M^-1 J^T so that the gaps (or the gap rates) of the feet in
// `mask` vanish (least squares for an inconsistent heave-only pair).
void project(const Konst& k, BodyState& b, unsigned mask, double sp, double cp, bool rates) {
  if (mask == 0) return;
  if (mask != 3u) {  // one contact
    int i = lowest(mask);
    double val = rates ? k.sys.gap_rate(b, i, sp, cp) : k.sys.gap(b, i, sp, cp);
    double z = -val / k.sys.delassus.w[i][i];
    if (rates) {
      b.velocity += k.sys.inv_mass * z;
      b.pitch_rate += k.sys.inv_inertia * k.sys.lever[i] * z;
    } else {
      b.height += k.sys.inv_mass * z;
      b.pitch += k.sys.inv_inertia * k.sys.lever[i] * z;
    }
    return;
  }
  std::array<double, max_feet> val{};
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(mask, i)) val[i] = rates ? k.sys.gap_rate(b, i, sp, cp) : k.sys.gap(b, i, sp, cp);
  std::array<double, max_feet> z{};
  detail::solve_block(k.sys.delassus, val, mask, z);
  double dy = 0, dth = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    dy += k.sys.inv_mass * z[i];
    dth += k.sys.inv_inertia * k.sys.lever[i] * z[i];
  }
  if (rates) {
    b.velocity += dy;
    b.pitch_rate += dth;
  } else {
    b.height += dy;
    b.pitch += dth;
  }
}

void fill_rates(const Konst& k, const BodyState& b, double sp, double cp, Event& ev) {
  for (int i = 0; i < k.sys.feet; ++i) ev.rate_before[i] = k.sys.gap_rate(b, i, sp, cp);
}

// A change of the stuck set at the current instant (no impulse): feet of A stick, the
// others of C separate.
Event change_contacts(const Konst& k, State& st, unsigned S, unsigned C, unsigned A, double sp, double cp) {
  Event ev;
  fill_rates(k, st.body, sp, cp, ev);
  unsigned stuck_new = A & ~S, released = S & ~A;
  snap(k, st.body, C, A, sp, cp);
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(C, i)) st.contact[static_cast<size_t>(i)] = has(A, i) ? FootContact::stuck : FootContact::free;
  release_slip(st, k.sys.feet);
  ev.kind = stuck_new ? EventKind::stick : EventKind::liftoff;
  ev.foot = stuck_new ? lowest(stuck_new) : lowest(released);
  ev.velocity_before = ev.rate_before[ev.foot];
  ev.velocity_after = k.sys.gap_rate(st.body, ev.foot, sp, cp);
  ev.simultaneous = popcount(stuck_new | released) > 1;
  ev.time = st.time;
  ev.state = st;
  return ev;
}

// The feet of `hit` touch the floor now (the state is at the event time): snap them,
// then solve the contact problem with the stuck feet (Newton impact LCP, or the
// acceleration-level problem for a zero-rate landing).
Event resolve_contact(const Konst& k_in, State& st, unsigned hit, int primary, double sp, double cp) {
  Konst k = k_in;
  if (k.sys.coupled) refresh_free_slips(k, st, sp, cp);
  Event ev;
  unsigned S = 0;
  for (int i = 0; i < k.sys.feet; ++i)
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) S |= bit(i);
  hit &= ~S;
  // A foot moving away from the floor strikes nothing (it may still take part in the
  // contact problem below, held to a non-negative rate, when it is on the floor).
  unsigned on_floor = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    if (has(S, i)) continue;
    if (k.sys.gap(st.body, i, sp, cp) <= gap_resolution(k, st.body, i)) on_floor |= bit(i);
    if (has(hit, i) && i != primary && k.sys.gap_rate(st.body, i, sp, cp) > rate_resolution(k, st.body, i))
      hit &= ~bit(i);
  }
  unsigned C = hit | S | on_floor;
  snap(k, st.body, C, S, sp, cp);
  std::array<double, max_feet> v{};
  unsigned approaching = 0;
  for (int i = 0; i < k.sys.feet; ++i) {
    v[i] = has(S, i) ? 0.0 : k.sys.gap_rate(st.body, i, sp, cp);
    ev.rate_before[i] = v[i];
    if (has(hit, i) && v[i] < -rate_resolution(k, st.body, i)) approaching |= bit(i);
  }
  if (approaching && !has(approaching, primary)) {
    primary = lowest(approaching);
    if (approaching == 3u && v[1] < v[0]) primary = 1;
  }
  ev.foot = primary;
  ev.velocity_before = v[primary];
  ev.time = st.time;
  if (!approaching) {
    unsigned landing = 0;
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(hit, i) && v[i] <= rate_resolution(k, st.body, i)) landing |= bit(i);
    if (!landing) {
      // A touch within rounding by a foot already moving away: nothing to resolve.
      ev.kind = EventKind::impact;
      ev.velocity_after = v[primary];
      ev.state = st;
      return ev;
    }
    hit = landing;
    C = hit | S;
    // Landing with zero relative velocity: straight to sticking if the force is positive.
    project(k, st.body, C, sp, cp, true);
    unsigned A = stuck_set(k, C, st.time.phase);
    snap(k, st.body, A, A, sp, cp);
    for (int i = 0; i < k.sys.feet; ++i)
      if (has(C, i)) st.contact[static_cast<size_t>(i)] = has(A, i) ? FootContact::stuck : FootContact::free;
    release_slip(st, k.sys.feet);
    if (A & hit) {
      ev.kind = EventKind::stick;
      if (!has(A, primary)) ev.foot = primary = lowest(A & hit);
      ev.velocity_before = v[primary];
    } else {
      ev.kind = EventKind::impact;  // a grazing touch: the foot goes on with zero rate
    }
    ev.velocity_after = k.sys.gap_rate(st.body, primary, sp, cp);
    ev.simultaneous = popcount(hit) > 1;
    ev.state = st;
    return ev;
  }
  ImpactSolution imp;
  if (k.sys.coupled) {
    // The impact process with friction (Stronge's restitution): the friction moment
    // changes the normal rates too
    double rtol = 0;
    for (int i = 0; i < k.sys.feet; ++i) rtol = std::max(rtol, rate_resolution(k, st.body, i));
    imp.impulse = friction_impact(k.sys, C, sp, cp, rtol, k.rate_tol, st.body).normal;
    for (int i = 0; i < k.sys.feet; ++i) imp.rate_after[i] = k.sys.gap_rate(st.body, i, sp, cp);
  } else {
    if (C == bit(primary)) {  // one contact: Newton's law in closed form
      imp.impulse[primary] = newton_impulse(v[primary], k.sys.restitution, k.sys.delassus.w[primary][primary]);
    } else {
      imp = newton_impact(k.sys.delassus, v, C, k.sys.restitution);
    }
    double dy = 0, dth = 0;
    for (int i = 0; i < k.sys.feet; ++i) {
      dy += k.sys.inv_mass * imp.impulse[i];
      dth += k.sys.inv_inertia * k.sys.lever[i] * imp.impulse[i];
    }
    st.body.velocity += dy;
    st.body.pitch_rate += dth;
    apply_friction_impulse(k.sys, imp.impulse, sp, cp, k.rate_tol, st.body);
  }
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(S, i) && imp.rate_after[i] > rate_resolution(k, st.body, i))
      st.contact[static_cast<size_t>(i)] = FootContact::free;
  release_slip(st, k.sys.feet);
  unsigned still = 0;
  for (int i = 0; i < k.sys.feet; ++i)
    if (st.contact[static_cast<size_t>(i)] == FootContact::stuck) still |= bit(i);
  project(k, st.body, still, sp, cp, true);
  ev.kind = EventKind::impact;
  ev.velocity_after = k.sys.gap_rate(st.body, primary, sp, cp);
  ev.simultaneous = popcount(approaching) > 1;
  ev.impulse = imp.impulse;
  ev.state = st;
  return ev;
}


}  // namespace gallop::rigid
