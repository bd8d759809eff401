// Newton shooting on the compliant engine's stroboscopic section (stroboscopic_orbit.hpp).
#include "gallop/analysis/stroboscopic_orbit.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>

#include "gallop/engine/carried_tangent.hpp"

namespace gallop {

namespace {

// The body fields the carried rows stand for, in their order.
double* body_field(BodyState& b, int row) {
  switch (row) {
    case 0: return &b.height;
    case 1: return &b.velocity;
    case 2: return &b.pitch;
    case 3: return &b.pitch_rate;
    default: return nullptr;
  }
}

// Columns a CarriedTangent holds at most (its matrices' compile-time bound).
constexpr int tangent_capacity = TangentMatrix::MaxColsAtCompileTime;

// c^T M = c^T to this (weighted, relative): the pre-stress of two holding feet is conserved.
constexpr double conserved_tolerance = 1e-7;

const char* const prestress_note =
    "; both feet hold through the whole orbit, so the difference of their springs, delta_0 - delta_1 - "
    "(d_0 - d_1) theta (the distance of their contact patches), is a parameter of it: multiplier 1 exactly, "
    "not listed";

double weighted_max(const Eigen::VectorXd& w, const Eigen::VectorXd& r) {
  return r.size() == 0 ? 0.0 : w.cwiseProduct(r).cwiseAbs().maxCoeff();
}

}  // namespace

int carried_body_rows(const ContactSystem& system) { return system.pitch ? 4 : 2; }

bool section_has_surge(const CompliantEngine& engine) {
  return engine.system().pitch && engine.system().friction > 0 && engine.tangential_stiffness(0) > 0;
}

Eigen::VectorXd section_coordinates(const StroboscopicSection& section, const State& s) {
  Eigen::VectorXd x(section.dim());
  BodyState b = s.body;
  for (int r = 0; r < section.body_rows; ++r) x(r) = *body_field(b, r);
  for (std::size_t k = 0; k < section.approach_feet.size(); ++k)
    x(section.body_rows + static_cast<int>(k)) = s.approach_speed[static_cast<std::size_t>(section.approach_feet[k])];
  if (section.surge) x(section.surge_row()) = s.body.surge_velocity;
  for (std::size_t k = 0; k < section.spring_feet.size(); ++k)
    x(section.spring_row(k)) = s.tangential_displacement[static_cast<std::size_t>(section.spring_feet[k])];
  return x;
}

State section_state(const StroboscopicSection& section, const State& base, const Eigen::VectorXd& x) {
  State s = base;
  for (int r = 0; r < section.body_rows; ++r) *body_field(s.body, r) = x(r);
  for (std::size_t k = 0; k < section.approach_feet.size(); ++k)
    s.approach_speed[static_cast<std::size_t>(section.approach_feet[k])] = x(section.body_rows + static_cast<int>(k));
  if (section.surge) s.body.surge_velocity = x(section.surge_row());
  for (std::size_t k = 0; k < section.spring_feet.size(); ++k)
    s.tangential_displacement[static_cast<std::size_t>(section.spring_feet[k])] = x(section.spring_row(k));
  return s;
}

Eigen::VectorXd section_weights(const StroboscopicSection& section, const ContactSystem& system) {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(section.dim());
  const double rho = std::sqrt(system.inertia / system.mass);
  const double body[4] = {system.omega, 1.0, system.omega * rho, rho};
  for (int r = 0; r < section.body_rows && r < 4; ++r) w(r) = body[r];
  for (std::size_t k = 0; k < section.spring_feet.size(); ++k) w(section.spring_row(k)) = system.omega;
  return w / system.speed_scale();
}

StroboscopicMap stroboscopic_map(const CompliantEngine& engine, const StroboscopicSection& section,
                                 const State& start, std::int64_t cycles, bool monodromy, std::int64_t max_events) {
  StroboscopicMap out;
  const ContactSystem& system = engine.system();
  const int n = section.dim();
  if (section.body_rows != carried_body_rows(system) || !body_field(out.end.body, section.body_rows - 1)) {
    out.failure = "the section's body rows are not the carried tangents' (" + std::to_string(section.body_rows) + ")";
    return out;
  }
  const SimTime horizon{start.time.cycle + cycles, start.time.phase};
  // One run to the horizon, carrying `tangent` (may be null); false with out.failure set.
  const auto run_to_horizon = [&](CarriedTangent* tangent) {
    State s = start;
    out.events = 0;
    out.feet_with_events = 0;
    try {
      for (;;) {
        const Event ev = engine.advance(s, horizon, tangent);
        if (ev.kind == EventKind::horizon) {
          if (ev.step_limit) {
            out.failure = "the engine's step budget ran out";
            return false;
          }
          break;
        }
        if (ev.foot >= 0) out.feet_with_events |= 1u << ev.foot;
        if (++out.events > max_events) {
          out.failure = "more than " + std::to_string(max_events) + " events in " + std::to_string(cycles) + " periods";
          return false;
        }
      }
    } catch (const std::exception& e) {
      out.failure = std::string("the engine failed: ") + e.what();
      return false;
    }
    out.end = s;
    return true;
  };
  if (!monodromy) {
    if (!run_to_horizon(nullptr)) return out;
  } else {
    out.monodromy.resize(n, n);
    for (int first = 0; first < n; first += tangent_capacity) {
      const int columns = std::min(tangent_capacity, n - first);
      CarriedTangent t(section.body_rows, system.feet, columns);
      for (int c = 0; c < columns; ++c) {
        const int j = first + c;
        if (j < section.body_rows) t.body(j, c) = 1;
        else if (j < section.surge_row()) t.approach(section.approach_feet[static_cast<std::size_t>(j - section.body_rows)], c) = 1;
        else if (section.surge && j == section.surge_row()) t.surge(0, c) = 1;
        else t.spring(section.spring_feet[static_cast<std::size_t>(j - section.spring_row(0))], c) = 1;
      }
      if (!run_to_horizon(&t)) return out;
      if (!t.valid) {
        out.tangents_lost = true;
        out.failure = "the engine carries no tangent vectors for this system";
        return out;
      }
      for (int c = 0; c < columns; ++c) {
        for (int r = 0; r < section.body_rows; ++r) out.monodromy(r, first + c) = t.body(r, c);
        for (std::size_t k = 0; k < section.approach_feet.size(); ++k)
          out.monodromy(section.body_rows + static_cast<int>(k), first + c) =
              t.approach(section.approach_feet[k], c);
        if (section.surge) out.monodromy(section.surge_row(), first + c) = t.surge(0, c);
        for (std::size_t k = 0; k < section.spring_feet.size(); ++k)
          out.monodromy(section.spring_row(k), first + c) = t.spring(section.spring_feet[k], c);
      }
    }
    if (!out.monodromy.allFinite()) {
      out.failure = "the carried tangents overflowed";
      return out;
    }
  }
  if (out.end.contact != start.contact) {
    out.failure = "the contact set at the section changed";
    return out;
  }
  if (section.surge && out.end.slip != start.slip) {
    out.failure = "the springs' stick and slip at the section changed";
    return out;
  }
  out.x = section_coordinates(section, out.end);
  out.ok = true;
  return out;
}

StroboscopicSection stroboscopic_section(const CompliantEngine& engine, const State& guess, std::int64_t cycles) {
  StroboscopicSection s;
  s.body_rows = carried_body_rows(engine.system());
  const StroboscopicMap m = stroboscopic_map(engine, s, guess, cycles, false);  // its events only
  s.surge = section_has_surge(engine);
  for (int i = 0; i < engine.system().feet; ++i) {
    const auto f = static_cast<std::size_t>(i);
    if (guess.contact[f] != FootContact::stuck) continue;
    // Without a run (it failed) every indenting foot's v0 is a coordinate.
    if (!m.ok || (m.feet_with_events >> i & 1u)) s.approach_feet.push_back(i);
    else s.held_feet.push_back(i);
    if (s.surge && guess.slip[f] == 0) s.spring_feet.push_back(i);  // holding: delta is free
  }
  return s;
}

std::vector<std::complex<double>> eigenvalues_by_modulus(const Eigen::MatrixXd& m) {
  std::vector<std::complex<double>> out;
  if (m.size() == 0) return out;
  const Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  for (int i = 0; i < m.rows(); ++i) out.push_back(es.eigenvalues()(i));
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::abs(a) > std::abs(b) || (std::abs(a) == std::abs(b) && a.imag() > b.imag());
  });
  return out;
}

SectionMultipliers section_multipliers(const StroboscopicSection& section, const ContactSystem& system,
                                       const Eigen::MatrixXd& monodromy) {
  SectionMultipliers out;
  const int n = section.dim();
  if (section.spring_feet.size() == 2 && monodromy.rows() == n && section.body_rows == 4) {
    // c . x = delta_0 - delta_1 - (d_0 - d_1) theta, in weighted coordinates (c_w = c / w).
    const Eigen::VectorXd w = section_weights(section, system);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
    c(section.spring_row(0)) = 1;
    c(section.spring_row(1)) = -1;
    c(2) = -(system.depth[static_cast<std::size_t>(section.spring_feet[0])] -
             system.depth[static_cast<std::size_t>(section.spring_feet[1])]);
    const Eigen::VectorXd cw = c.cwiseQuotient(w).normalized();
    const Eigen::MatrixXd Mw = w.asDiagonal() * monodromy * w.cwiseInverse().asDiagonal();
    if ((Mw.transpose() * cw - cw).cwiseAbs().maxCoeff() <= conserved_tolerance * std::max(1.0, Mw.cwiseAbs().maxCoeff())) {
      // M maps c's orthogonal complement into itself: its multipliers there are M's but the 1.
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(cw);
      const Eigen::MatrixXd Q = (qr.householderQ() * Eigen::MatrixXd::Identity(n, n)).rightCols(n - 1);
      out.prestress_conserved = true;
      out.multipliers = eigenvalues_by_modulus(Q.transpose() * Mw * Q);
      return out;
    }
  }
  out.multipliers = eigenvalues_by_modulus(monodromy);
  return out;
}

StroboscopicOrbit solve_stroboscopic_orbit(const CompliantEngine& engine, const State& guess, std::int64_t cycles,
                                           const StroboscopicNewtonOptions& options) {
  StroboscopicOrbit out;
  out.cycles = cycles;
  out.section = stroboscopic_section(engine, guess, cycles);
  const StroboscopicSection& sec = out.section;
  const Eigen::VectorXd w = section_weights(sec, engine.system());
  const Eigen::VectorXd x0 = section_coordinates(sec, guess);
  const double ceiling =
      options.noise_factor * std::max(engine.options().abs_tolerance, engine.options().rel_tolerance);
  const auto at = [&](const Eigen::VectorXd& x) { return stroboscopic_map(engine, sec, section_state(sec, guess, x), cycles); };

  Eigen::VectorXd x = x0;
  StroboscopicMap m = at(x);
  if (!m.ok) {
    out.failure = m.failure;
    return out;
  }
  double res = weighted_max(w, m.x - x);
  out.start_residual = res;
  const int n = sec.dim();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  for (;;) {
    if (res <= options.tolerance) {
      out.converged = true;
      break;
    }
    if (out.iterations >= options.max_iterations) {
      out.converged = res <= ceiling;
      if (!out.converged) out.failure = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
      break;
    }
    // (M - I) dx = -(P(x) - x), solved in weighted coordinates.
    const Eigen::MatrixXd A = w.asDiagonal() * (m.monodromy - I) * w.cwiseInverse().asDiagonal();
    const Eigen::VectorXd dx = w.cwiseInverse().cwiseProduct(A.colPivHouseholderQr().solve(-w.cwiseProduct(m.x - x)));
    double step = 1;
    bool accepted = false;
    StroboscopicMap trial;
    for (int h = 0; h <= options.step_halvings; ++h, step *= 0.5) {
      trial = at(x + step * dx);
      if (trial.ok && weighted_max(w, trial.x - (x + step * dx)) < res) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // Stalled: at the integrator's noise floor, or no orbit here.
      out.converged = res <= ceiling;
      if (!out.converged) out.failure = "Newton stalled at a weighted residual of " + std::to_string(res);
      break;
    }
    x += step * dx;
    m = trial;
    const double next = weighted_max(w, m.x - x);
    ++out.iterations;
    const bool slow = next > 0.5 * res;
    res = next;
    if (slow && res <= ceiling) {
      out.converged = true;  // no longer halving: the noise floor
      break;
    }
  }
  out.residual = res;
  out.state = section_state(sec, guess, x);
  out.distance = weighted_max(w, x - x0);
  out.monodromy = m.monodromy;
  const SectionMultipliers sm = section_multipliers(sec, engine.system(), m.monodromy);
  out.multipliers = sm.multipliers;
  out.prestress_conserved = sm.prestress_conserved;
  out.max_modulus = out.multipliers.empty() ? 0.0 : std::abs(out.multipliers.front());
  return out;
}

SectionGuess stroboscopic_guess(const CompliantEngine& engine, const State& on_orbit, std::int64_t cycles,
                                int mode_samples) {
  SectionGuess out;
  const SimTime horizon{on_orbit.time.cycle + cycles, on_orbit.time.phase};
  // The springs' modes change without an event: stop at a grid to see them (a change
  // between two stops ends the stretch at the earlier one and starts the next at the later).
  const bool modes = section_has_surge(engine) && mode_samples > 0;
  const double grid = 2 * std::numbers::pi / std::max(mode_samples, 1);
  SimTime from = on_orbit.time, best_from = on_orbit.time, stop = on_orbit.time;
  double best = -1;
  State s = on_orbit;
  const auto stretch = [&](const SimTime& end) {
    const double span = end.phase_since(from);
    if (span > best) best = span, best_from = from;
  };
  try {
    for (std::int64_t events = 0;;) {
      const SimTime grid_stop = stop.shifted(grid);
      const bool last = !(modes && grid_stop < horizon);
      const auto slip_before = s.slip;
      const Event ev = engine.advance(s, last ? horizon : grid_stop, nullptr);
      if (ev.step_limit || events > 100000) {
        out.failure = "the run to the section did not reach it";
        return out;
      }
      if (ev.kind != EventKind::horizon) {
        ++events;
        stretch(ev.time);
        from = stop = ev.time;
        continue;
      }
      if (modes && s.slip != slip_before) {
        stretch(stop);
        from = ev.time;
      }
      stop = ev.time;
      if (last) {
        stretch(ev.time);
        break;
      }
    }
    const SimTime mid = best_from.shifted(0.5 * best);
    s = on_orbit;
    for (;;) {
      const Event ev = engine.advance(s, mid, nullptr);
      if (ev.kind == EventKind::horizon) break;
    }
  } catch (const std::exception& e) {
    out.failure = std::string("the engine failed: ") + e.what();
    return out;
  }
  out.ok = true;
  out.state = s;
  return out;
}

FloquetResult compliant_floquet(const CompliantEngine& engine, const State& on_orbit, std::int64_t cycles,
                                const StroboscopicNewtonOptions& options) {
  FloquetResult out;
  if (cycles < 1) return out;
  CompliantOptions o = engine.options();
  o.steady_skip = false;  // a skip would lose the tangents
  const CompliantEngine shooting(engine.system(), o);
  const SectionGuess guess = stroboscopic_guess(shooting, on_orbit, cycles);
  if (!guess.ok) {
    out.note = guess.failure;
    return out;
  }
  const StroboscopicOrbit orbit = solve_stroboscopic_orbit(shooting, guess.state, cycles, options);
  std::string held;
  for (int i : orbit.section.held_feet)
    held += (held.empty() ? "" : ", ") + std::to_string(i);
  std::string neutral =
      held.empty() ? ""
                   : "; the approach speed of the contact of foot " + held +
                         " (it lasts the whole orbit) is a parameter of it: multiplier 1 exactly, not listed";
  if (orbit.converged && orbit.distance <= options.same_orbit) {
    if (orbit.prestress_conserved) neutral += prestress_note;
    out.computed = true;
    out.method = "newton";
    out.multipliers = orbit.multipliers;
    out.max_modulus = orbit.max_modulus;
    out.iterations = orbit.iterations;
    out.residual = orbit.residual;
    out.note = neutral.empty() ? "" : neutral.substr(2);
    return out;
  }
  std::string why = orbit.converged ? "Newton converged to another orbit" : "Newton: " + orbit.failure;
  const StroboscopicMap m = stroboscopic_map(shooting, orbit.section, guess.state, cycles);
  if (!m.ok) {
    out.note = m.tangents_lost ? m.failure : why + "; " + m.failure;
    return out;
  }
  const SectionMultipliers sm = section_multipliers(orbit.section, engine.system(), m.monodromy);
  if (sm.prestress_conserved) neutral += prestress_note;
  out.computed = true;
  out.method = "monodromy";
  out.multipliers = sm.multipliers;
  out.max_modulus = out.multipliers.empty() ? 0.0 : std::abs(out.multipliers.front());
  out.note = why + neutral;
  return out;
}

}  // namespace gallop
