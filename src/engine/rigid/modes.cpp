// The rigid engine's modes: each stuck set's forces, the body's closed form and the
// tables built once per engine (modes.hpp).
#include "modes.hpp"

namespace gallop::rigid {

Forces compute_stuck_forces(const ContactSystem& sys, unsigned A) {
  const StuckForces sf = sys.stuck_forces(A);
  Forces f;
  f.ok = sf.ok;
  for (int i = 0; i < sys.feet; ++i) f.N[i] = sf.force[i];
  return f;
}
Forces compute_stuck_forces(const ContactSystem& sys, unsigned A, const std::array<std::int8_t, max_feet>& slip) {
  const StuckForces sf = sys.stuck_forces(A, slip);
  Forces f;
  f.ok = sf.ok;
  for (int i = 0; i < sys.feet; ++i) f.N[i] = sf.force[i], f.F[i] = sf.tangential[i];
  return f;
}

Harmonic gap_accel(const ContactSystem& sys, unsigned A, const Forces& f, int j) {
  Harmonic F = sys.free_gap_acceleration(j);
  for (int i = 0; i < sys.feet; ++i)
    if (has(A, i)) {
      F.axpy(sys.delassus.w[j][i], f.N[i]);
      if (sys.coupled) F.axpy(sys.w_nt(j, i), f.F[i]);
    }
  return F;
}

Mode make_mode(const Konst& k, unsigned A, const Forces& f, const BodyState& b, double sp0, double cp0) {
  Mode m;
  m.stuck = A;
  m.index = k.mode(A);
  m.f = &f;
  if (A == 0) {
    m.Y = Harmonic{.c0 = b.height, .c1 = b.velocity, .c2 = -0.5 * k.sys.gravity};
    m.th = Harmonic{.c0 = b.pitch, .c1 = b.pitch_rate};
    m.X = Harmonic{.c0 = b.surge, .c1 = b.surge_velocity, .c2 = -0.5 * k.sys.load * k.sys.inv_mass};
    return m;
  }
  Harmonic ya{-k.sys.gravity}, ta{}, xa{-k.sys.load * k.sys.inv_mass};
  for (int i = 0; i < k.sys.feet; ++i)
    if (has(A, i)) {
      ya.axpy(k.sys.inv_mass, f.N[i]);
      ta.axpy(k.sys.inv_inertia * k.sys.lever[i], f.N[i]);
      if (k.sys.coupled) {
        ta.axpy(k.sys.inv_inertia * k.sys.depth[i], f.F[i]);
        xa.axpy(k.sys.inv_mass, f.F[i]);
      }
    }
  m.Y = integrated_twice(ya, b.height, b.velocity, sp0, cp0, k.sys.omega);
  m.th = integrated_twice(ta, b.pitch, b.pitch_rate, sp0, cp0, k.sys.omega);
  if (k.sys.coupled) m.X = integrated_twice(xa, b.surge, b.surge_velocity, sp0, cp0, k.sys.omega);
  return m;
}

void fill_tables(Konst& k, Tables& tab) {
  const double arc_min = k.opt.tangency_half_width;
  // One entry per stuck set; coupled, per stuck set and slip pattern (3 x 3 patterns,
  // a free foot's slip ignored).
  const int patterns = k.sys.coupled ? 9 : 1;
  for (int pattern = 0; pattern < patterns; ++pattern) {
    k.slip = {static_cast<std::int8_t>(pattern % 3 - 1), static_cast<std::int8_t>(pattern / 3 - 1)};
    for (unsigned A = 0; A < 4; ++A) {
      const int mi = k.mode(A);
      Forces& f = tab.forces[mi];
      f = k.sys.coupled ? compute_stuck_forces(k.sys, A, k.slip) : compute_stuck_forces(k.sys, A);
      const Mode m = make_mode(k, A, f, BodyState{}, 0.0, 1.0);  // its sinusoids do not depend on the state
      for (int j = 0; j < k.sys.feet; ++j) {
        if (has(A, j)) {
          tab.force_arc[mi][j] = make_arc(f.N[j], arc_min);
          continue;
        }
        tab.accel[mi][j] = gap_accel(k.sys, A, f, j);
        tab.jerk[mi][j] = std::hypot(tab.accel[mi][j].s, tab.accel[mi][j].c) * k.sys.omega;
        tab.accel_arc[mi][j] = make_arc(tab.accel[mi][j], arc_min);
        Harmonic q = m.Y;
        q.axpy(k.sys.lever[j], m.th);
        q.s += k.sys.us[j];
        q.c += k.sys.uc[j];
        tab.gap_amp[mi][j] = std::hypot(q.s, q.c);
        tab.gap_phase[mi][j] = std::atan2(q.c, q.s);
        const double offset = A == 0 ? k.sys.phase[j] : tab.gap_phase[mi][j];
        tab.gap_phase_sin[mi][j] = std::sin(offset);
        tab.gap_phase_cos[mi][j] = std::cos(offset);
      }
      if (!k.sys.coupled) continue;
      Harmonic plus{}, minus{};  // the gripping feet's cone: mu sum N_g +- sum F_g
      for (int g = 0; g < k.sys.feet; ++g)
        if (has(A, g) && k.slip[g] == 0) {
          plus.axpy(k.sys.friction, f.N[g]);
          minus.axpy(k.sys.friction, f.N[g]);
          plus.axpy(1.0, f.F[g]);
          minus.axpy(-1.0, f.F[g]);
        }
      tab.cone_plus[mi] = make_arc(plus, arc_min);
      tab.cone_minus[mi] = make_arc(minus, arc_min);
    }
  }
}

}  // namespace gallop::rigid
