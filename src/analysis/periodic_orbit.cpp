#include "gallop/analysis/periodic_orbit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace gallop {
namespace {

constexpr int iY = 0, iV = 1, iT = 2, iW = 3;


TangentVector to_vector(const TangentModel& m, const SectionState& z) {
  TangentVector v(m.dim());
  v(0) = z.phase;
  v(1) = z.velocity;
  if (m.pitch()) {
    v(2) = z.pitch;
    v(3) = z.pitch_rate;
  }
  return v;
}
SectionState from_vector(const TangentModel& m, const TangentVector& v) {
  SectionState z;
  z.phase = v(0);
  z.velocity = v(1);
  if (m.pitch()) {
    z.pitch = v(2);
    z.pitch_rate = v(3);
  }
  return z;
}

}  // namespace

State section_to_state(const TangentModel& model, int foot, const SectionState& z) {
  State s;
  s.time = SimTime::from_phase(z.phase);
  s.body.pitch = model.pitch() ? z.pitch : 0.0;
  s.body.pitch_rate = model.pitch() ? z.pitch_rate : 0.0;
  s.body.height = -model.lever(foot) * s.body.pitch - model.foot_position(foot, s.time.phase);
  s.body.velocity = z.velocity;
  return s;
}

FloorClearance floor_clearance(const ContactSystem& system, const State& s) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  FloorClearance out;
  const double sp = std::sin(s.time.phase), cp = std::cos(s.time.phase);
  for (int i = 0; i < system.feet; ++i) {
    const double gap = system.gap(s.body, i, sp, cp);
    const double level = 1e-12 * system.length_scale() +
                         8 * eps * (std::fabs(s.body.height) + std::fabs(system.lever[i] * s.body.pitch) +
                                    std::fabs(system.amplitude[i]));
    if (gap < out.gap) out.gap = gap, out.foot = i;
    if (gap < -level) out.through = true;
  }
  return out;
}

namespace {

// The map's check of a state of the orbit (the section state: `event` 0): false, with the
// failure said, when a foot is through the floor.
bool clear_of_floor(const ContactSystem& system, const State& s, std::int64_t event, ReturnMap& out) {
  const FloorClearance c = floor_clearance(system, s);
  if (c.gap < out.floor_gap) out.floor_gap = c.gap, out.floor_foot = c.foot;
  if (!c.through) return true;
  char text[96];
  if (event == 0)
    std::snprintf(text, sizeof text, "foot %d is below the floor (gap %.3g m) at the section impact", c.foot, c.gap);
  else
    std::snprintf(text, sizeof text, "foot %d is below the floor (gap %.3g m) after event %lld", c.foot, c.gap,
                  static_cast<long long>(event));
  out.failure = text;
  return false;
}

}  // namespace

template <LinearisableEngine Engine>
ReturnMap return_map(const Engine& engine, const TangentModel& model, int foot, const SectionState& z, int impacts,
                     bool jacobian, std::int64_t max_events) {
  ReturnMap out;
  const int d = model.dim();
  const double omega = model.omega();
  State st = section_to_state(model, foot, z);
  out.start = st.time;
  if (!clear_of_floor(model.system(), st, 0, out)) return out;
  // Start: dx(t0) = dx0/dz dz - f+ dt0, dt0 = dphi / omega.
  TangentMatrix Phi = TangentMatrix::Zero(d, d);
  if (jacobian) {
    const TangentVector f = model.field(st.body, st.time.phase, 0);
    Phi(iY, 0) = -model.foot_velocity(foot, st.time.phase) / omega;
    Phi.col(0) -= f / omega;
    Phi(iV, 1) = 1;
    if (model.pitch()) {
      Phi(iY, 2) = -model.lever(foot);
      Phi(iT, 2) = 1;
      Phi(iW, 3) = 1;
    }
  }
  const SimTime horizon{st.time.cycle + 1'000'000'000LL, st.time.phase};
  State prev = st;
  int count = 0;
  for (std::int64_t n = 0; n < max_events; ++n) {
    const Event ev = engine.advance(st, horizon);
    ++out.events;
    out.itinerary = out.itinerary * 1099511628211ULL + 1 + static_cast<std::uint64_t>(ev.kind) * max_feet +
                    static_cast<std::uint64_t>(ev.foot < 0 ? 0 : ev.foot);
    if (ev.kind == EventKind::horizon) {
      out.failure = "no impact before the time bound";
      return out;
    }
    TangentMatrix Phi_minus;
    if (jacobian) {
      Phi_minus = model.flight(ev.time.seconds_since(prev.time, omega)) * Phi;
      Phi = model.jump(prev, ev) * Phi_minus;
    }
    prev = ev.state;
    if (!clear_of_floor(model.system(), ev.state, n + 1, out)) return out;
    if (ev.kind == EventKind::stick) out.sticks = true;
    if (ev.kind != EventKind::impact) continue;
    if (++count < impacts) continue;
    if (ev.foot != foot) {
      out.failure = "impact " + std::to_string(impacts) + " is of foot " + std::to_string(ev.foot) + ", not " +
                    std::to_string(foot);
      return out;
    }
    if (model.stuck_set(ev.state) != 0) {
      out.failure = "a foot is stuck at the section impact";
      return out;
    }
    out.end = ev.time;
    out.z = SectionState{ev.time.phase, ev.state.body.velocity, ev.state.body.pitch, ev.state.body.pitch_rate};
    if (!model.pitch()) out.z.pitch = out.z.pitch_rate = 0;
    if (jacobian) {
      // End: dt1 = -n . dx(t1-) / g'-, dz1 = (omega dt1, [dx(t1+) + f+ dt1] without Y).
      const double vminus = ev.velocity_before;
      const Eigen::RowVectorXd dt1 = -(model.gap_gradient(foot).transpose() * Phi_minus) / vminus;
      const TangentVector f = model.field(ev.state.body, ev.time.phase, 0);
      out.jacobian = TangentMatrix::Zero(d, d);
      out.jacobian.row(0) = omega * dt1;
      out.jacobian.row(1) = Phi.row(iV) + f(iV) * dt1;
      if (model.pitch()) {
        out.jacobian.row(2) = Phi.row(iT) + f(iT) * dt1;
        out.jacobian.row(3) = Phi.row(iW) + f(iW) * dt1;
      }
    }
    out.ok = true;
    return out;
  }
  out.failure = "event bound reached before impact " + std::to_string(impacts);
  return out;
}

std::vector<std::complex<double>> multipliers_of(const TangentMatrix& m) {
  std::vector<std::complex<double>> out;
  if (m.rows() == 0) return out;
  Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(m), false);
  for (int i = 0; i < es.eigenvalues().size(); ++i) out.push_back(es.eigenvalues()(i));
  std::stable_sort(out.begin(), out.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
    return a.imag() > b.imag();
  });
  return out;
}

TangentMatrix monodromy(const TangentModel& model, const State& start, const std::vector<Event>& events) {
  TangentMatrix Phi = TangentMatrix::Identity(model.dim(), model.dim());
  State prev = start;
  for (const Event& ev : events) {
    Phi = model.jump(prev, ev) * model.flight(ev.time.seconds_since(prev.time, model.omega())) * Phi;
    prev = ev.state;
  }
  return Phi;
}

TangentVector rounding_floor(const TangentMatrix& jacobian, const SectionState& z, std::int64_t cycles, int events) {
  const int d = static_cast<int>(jacobian.rows());
  constexpr double eps = std::numeric_limits<double>::epsilon();
  TangentVector in(d);
  in(0) = (2 * std::numbers::pi) * static_cast<double>(cycles + std::max(events, 1));
  in(1) = std::fabs(z.velocity);
  if (d == 4) {
    in(2) = std::fabs(z.pitch);
    in(3) = std::fabs(z.pitch_rate);
  }
  return 2 * eps * (jacobian.cwiseAbs() * in);
}

namespace {

// The residual F(z) - z - (2 pi K, 0, ...), exact in the whole cycles, and its scaled norm;
// floor: the norm the map's rounding alone gives it (rounding_floor).
struct Residual {
  TangentVector g;
  double norm = 0;
  double floor = 0;
};
Residual residual(const TangentModel& model, const SectionState& z, const ReturnMap& r, std::int64_t cycles) {
  Residual out;
  const int d = model.dim();
  out.g.resize(d);
  out.g(0) = (2 * std::numbers::pi) * static_cast<double>(r.end.cycle - r.start.cycle - cycles) + (r.end.phase - r.start.phase);
  out.g(1) = r.z.velocity - z.velocity;
  if (model.pitch()) {
    out.g(2) = r.z.pitch - z.pitch;
    out.g(3) = r.z.pitch_rate - z.pitch_rate;
  }
  // Scales: phase in rad; every other component as a speed over the orbit's speed scale.
  const double vs = std::max(std::fabs(z.velocity), model.gravity() / model.omega());
  const TangentVector& w = model.weights();
  double n = std::fabs(out.g(0));
  for (int i = 1; i < d; ++i) n = std::max(n, std::fabs(out.g(i)) * w(i) / vs);
  out.norm = n;
  if (r.jacobian.rows() == d) {
    const TangentVector f = rounding_floor(r.jacobian, z, cycles, r.events);
    double fl = f(0);
    for (int i = 1; i < d; ++i) fl = std::max(fl, f(i) * w(i) / vs);
    // At most 1e-6 (near a grazing DF grows without bound, and the linear estimate with it).
    out.floor = std::min(fl, 1e-6);
  }
  return out;
}

}  // namespace

template <LinearisableEngine Engine>
PeriodicOrbit solve_periodic_orbit(const Engine& engine, const TangentModel& model, int foot,
                                   const SectionState& guess, int impacts, std::int64_t cycles,
                                   const NewtonOptions& options) {
  PeriodicOrbit out;
  out.foot = foot;
  out.impacts = impacts;
  out.cycles = cycles;
  const int d = model.dim();
  SectionState z = guess;
  ReturnMap r = return_map(engine, model, foot, z, impacts, true);
  if (!r.ok) {
    out.failure = "the guess: " + r.failure;
    return out;
  }
  Residual res = residual(model, z, r, cycles);
  for (int it = 0; it < options.max_iterations && res.norm > options.tolerance; ++it) {
    out.iterations = it + 1;
    const TangentMatrix A = r.jacobian - TangentMatrix::Identity(d, d);
    const TangentVector step = Eigen::MatrixXd(A).colPivHouseholderQr().solve(Eigen::VectorXd(-res.g));
    if (!step.allFinite()) {
      out.failure = "singular Newton system (a multiplier at +1: a fold)";
      break;
    }
    double lambda = 1;
    bool accepted = false, ran = false;
    std::string blocked;
    for (int h = 0; h < options.step_halvings; ++h, lambda *= 0.5) {
      const SectionState zt = from_vector(model, to_vector(model, z) + lambda * step);
      ReturnMap rt = return_map(engine, model, foot, zt, impacts, true);
      if (!rt.ok) {
        blocked = rt.failure;
        continue;
      }
      ran = true;
      Residual rest = residual(model, zt, rt, cycles);
      if (rest.norm < res.norm || rest.norm <= options.tolerance) {
        z = zt;
        r = rt;
        res = rest;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // Every step, however short, leaves the map's sequence of events (a foot through the
      // floor, another foot struck first): z sits on the edge of the orbit's domain with
      // the fixed point beyond it, not at a rounding floor.
      if (!ran) {
        out.failure = "Newton blocked at residual " + std::to_string(res.norm) + ": " + blocked;
        out.blocked = true;
        break;
      }
      // Rounding floor reached: accept if the residual is already tiny.
      if (res.norm < options.floor_factor * options.tolerance || res.norm <= res.floor) break;
      out.failure = "Newton stalled at residual " + std::to_string(res.norm);
      break;
    }
  }
  out.z = z;
  out.residual = res.norm;
  out.sticks = r.sticks;
  out.jacobian = r.jacobian;
  out.multipliers = multipliers_of(r.jacobian);
  out.max_modulus = out.multipliers.empty() ? 0 : std::abs(out.multipliers.front());
  out.converged = out.blocked ? res.norm <= options.tolerance
                              : res.norm < options.floor_factor * options.tolerance || res.norm <= res.floor;
  if (out.converged) out.failure.clear();
  else if (out.failure.empty()) out.failure = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
  // Report the section phase in [0, 2 pi).
  out.z.phase = r.start.phase;
  return out;
}

template <LinearisableEngine Engine>
PeriodicOrbit scan_periodic_orbit(const Engine& engine, const TangentModel& model, int impacts, std::int64_t cycles,
                                  int phases, const NewtonOptions& options) {
  const double v = model.gravity() * std::numbers::pi * static_cast<double>(cycles) /
                   (model.omega() * static_cast<double>(impacts));
  PeriodicOrbit found;
  for (int foot = 0; foot < model.feet(); ++foot)
    for (int i = 0; i < phases; ++i) {
      SectionState guess;
      guess.phase = (2 * std::numbers::pi) * i / phases;
      guess.velocity = v;
      PeriodicOrbit o = solve_periodic_orbit(engine, model, foot, guess, impacts, cycles, options);
      if (!o.converged) continue;
      if (o.max_modulus < 1) return o;
      if (!found.converged) found = std::move(o);
    }
  if (!found.converged)
    found.failure = "no " + std::to_string(impacts) + "/" + std::to_string(cycles) + " orbit from " +
                    std::to_string(phases) + " phases per foot";
  return found;
}

template ReturnMap return_map(const RigidEngine&, const TangentModel&, int, const SectionState&, int, bool,
                              std::int64_t);
template PeriodicOrbit solve_periodic_orbit(const RigidEngine&, const TangentModel&, int, const SectionState&, int,
                                            std::int64_t, const NewtonOptions&);
template PeriodicOrbit scan_periodic_orbit(const RigidEngine&, const TangentModel&, int, std::int64_t, int,
                                           const NewtonOptions&);

}  // namespace gallop
