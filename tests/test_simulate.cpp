// simulate() against physics: the momentum balance of its rigid contact-force
// accounting (the floor carries the weight on average), angular momentum per foot with
// pitch, bodies coming to rest, the transient / kept window, closed-form apex heights and
// times of the table limit, and the kinematic extremes against the event stream itself.
//
// Momentum theorem used throughout. Over the kept window (from the state just after the
// window's first event to the state just after its last one, W seconds) the floor's
// impulses J_i (foot i; simulate reports J_i / W as contact_force_mean_n[i]) satisfy
//     sum_i J_i       = m g W + m (Y'_end - Y'_start)            (vertical momentum)
//     sum_i r_i J_i   = I (theta'_end - theta'_start)            (angular momentum about
//                                                                 the centre of mass; pitch)
// On a periodic orbit observed over whole periods the velocities return, so the mean total
// force is exactly m g and, with pitch, sum r_i F_i = 0: two equations that fix both
// feet's means. Heave-only with both feet stuck the split is not determined (simulate takes
// the minimum-norm one), so there only the total is a physical fact.
//
// Chatter tails. The engine sums a chatter tail (bounce with post-impact rate v on a gap
// accelerating at a0 < 0) to its accumulation point tau = 2 v / (|a0| (1 - e)) later,
// moving the body along the STUCK trajectory over the tail (rigid_engine.cpp), and
// simulate credits the floor with the impulse that trajectory implies: -m_eff v (the
// rate zeroed at the bounce, shared through W with a foot already stuck) plus the stuck
// force -m_eff a(t) over the tail. So the balance is exact, chatter or not. What the
// tail approximates is the sum of its Newton impulses, m_eff v (1 + e)/(1 - e) for a
// constant a0; with a(t) = -g + u_i''(t) the two differ by m_eff delta,
//     delta = integral over the tail of (a(t) - a0) = u_i'(t1) - u_i'(t0) - u_i''(t0) tau,
//     |delta| <= max|u_i'''| tau^2 / 2 = A_i omega^3 tau^2 / 2.
// A tail is summed only when |g'''| tau <= chatter_tolerance |a0| (RigidOptions), so that
// difference is at most chatter_tolerance / (1 + e) of the Newton sum (or the tail is a
// sub-1e-9 m/s one under the velocity criterion): the tests check that bound too, for
// tails whose other foot is free (then a0 = -g + u_i'').
#include "catch_compat.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gallop/analysis/simulate.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design_keys.hpp"
#include "kept_window.hpp"
#include "table_limit.hpp"

using namespace gallop;
using namespace gallop::test;

namespace {

constexpr double pi = std::numbers::pi;

// Every event simulate() sees, in order (the EventTap).
struct Tape {
  std::vector<Event> events;
  EventTap tap() {
    return [this](const Event& ev) { events.push_back(ev); };
  }
};

bool is_section(const Event& ev) { return is_point(ev) || ev.kind == EventKind::liftoff; }

Design design_of(std::initializer_list<std::pair<const char*, const char*>> keys) {
  Design d;
  for (const auto& [k, v] : keys) set_key(d, k, v);
  validate(d);
  return d;
}

// Just after an impact of the period-1 table orbit (one impact every n periods):
// phase phi* with cos(phi*) = Gamma_n / Gamma (the stable branch), ball velocity n pi g / omega,
// on the table at s(phi*) = A sin(phi*).
State table_orbit_start(const Plant& p, int n, double gamma, double e) {
  State s;
  const double phi = std::acos(gamma_n(n, e) / gamma);
  s.time.phase = phi;
  s.body.height = p.feet[0].amplitude_m * std::sin(phi);
  s.body.velocity = n * pi * p.gravity / p.omega_rad_s;
  return s;
}

// One simulate() run with its event stream.
struct Run {
  Design design;
  Plant plant;  // what simulate runs (the table's mass for the table limit)
  SimulateOptions options;
  State initial;
  Tape tape;
  SimulationSummary summary;
  double omega() const { return plant.omega_rad_s; }
  double weight() const { return plant.body.mass_kg * plant.gravity; }
};

Run run(const Design& d, SimulateOptions o) {
  Run r;
  r.design = d;
  r.plant = analyze(d).plant;  // body.mass_kg is table.mass for the table limit
  o.stability = false;         // not under test here, and the file stays fast
  r.options = o;
  r.initial = o.initial ? *o.initial : initial_state(d, contact_system(d, analyze(d)));
  r.summary = simulate(d, analyze(d), o, r.tape.tap());
  return r;
}

// A run whose kept window spans whole periods of its orbit: a first run finds the period
// P, the second keeps a multiple of P (at least min_impacts) after the same transient.
Run run_periodic(const Design& d, std::int64_t transient, std::int64_t min_impacts,
                 std::optional<State> initial = {}) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = min_impacts;
  o.initial = initial;
  const Run probe = run(d, o);
  REQUIRE(probe.summary.classification.motion == MotionClass::periodic);
  const std::int64_t P = probe.summary.classification.period;
  REQUIRE(P > 0);
  o.impacts = P * ((min_impacts + P - 1) / P);
  Run r = run(d, o);
  REQUIRE(r.summary.classification.motion == MotionClass::periodic);
  REQUIRE(r.summary.classification.period == P);
  REQUIRE(r.summary.kept == o.impacts);
  return r;
}

// The kept window (kept_window.hpp): the states just after its first and last events, and
// the tape indices of the events inside it (first, last].
Window kept_window(const Run& r) {
  return test::kept_window(r.tape.events, r.initial, r.summary, r.options.transient, r.omega());
}

// Chatter tails in the window (module comment): per foot, the drift sum_k m_eff delta_k
// by which the tails' Newton sums (`credit`) exceed the engine's trajectory, and its
// bound sum_k m_eff A omega^3 tau_k^2 / 2 (N s).
struct Tails {
  int count = 0;
  int beside_stuck = 0;  // tails of a foot whose other foot was stuck (drift formula not valid)
  double drift[max_feet] = {0, 0};
  double bound[max_feet] = {0, 0};
  double credit[max_feet] = {0, 0};
};

double effective_mass(const Run& r, int i) {
  const double m = r.plant.body.mass_kg, I = r.plant.body.pitch_inertia_kgm2;
  const double lever = r.plant.feet[static_cast<std::size_t>(i)].lever_m;
  return 1.0 / (1.0 / m + (pitch_of(r.design) ? lever * lever / I : 0.0));
}

Tails chatter_tails(const Run& r, const Window& w) {
  Tails t;
  const auto& ev = r.tape.events;
  const double om = r.omega(), e = r.design.contact.restitution;
  for (std::size_t k = static_cast<std::size_t>(w.first + 1); k < w.last; ++k) {
    if (!(ev[k].kind == EventKind::stick && ev[k].chatter_impacts > 0)) continue;
    ++t.count;
    const int i = ev[k].foot;
    const State& before = k > 0 ? ev[k - 1].state : r.initial;  // the bounce the tail starts at
    if (r.plant.feet.size() == 2 && before.contact[static_cast<std::size_t>(1 - i)] == FootContact::stuck)
      ++t.beside_stuck;
    const FootMotion& f = r.plant.feet[static_cast<std::size_t>(i)];
    const double tau = ev[k].time.seconds_since(before.time, om);
    const double p0 = before.time.phase + f.phase_rad, half = 0.5 * om * tau;
    // u' = A omega cos(phi + psi), u'' = -A omega^2 sin(phi + psi);
    // delta = u'(t1) - u'(t0) - u''(t0) tau, the cosine difference in product form.
    const double delta = f.amplitude_m * om * (-2 * std::sin(p0 + half) * std::sin(half) + std::sin(p0) * om * tau);
    const double me = effective_mass(r, i);
    t.drift[i] += me * delta;
    t.bound[i] += me * f.amplitude_m * om * om * om * tau * tau / 2;
    t.credit[i] += me * std::fabs(ev[k].velocity_before) * (1 + e) / (1 - e);
  }
  return t;
}

double impulse(const Run& r, const Window& w, int i) {
  return r.summary.contact_force_mean_n[static_cast<std::size_t>(i)] * w.seconds;
}

double periods(const Run& r, const Window& w) { return w.seconds * r.omega() / (2 * pi); }

int stick_events(const Run& r, const Window& w) {
  int n = 0;
  for (std::size_t k = static_cast<std::size_t>(w.first + 1); k < w.last; ++k)
    n += r.tape.events[k].kind == EventKind::stick;
  return n;
}

// The two feet's mean forces that carry the weight with no net torque about the centre
// of mass: F0 + F1 = m g, r0 F0 + r1 F1 = 0.
std::pair<double, double> static_split(const Run& r) {
  const double r0 = r.plant.feet[0].lever_m, r1 = r.plant.feet[1].lever_m, mg = r.weight();
  return {mg * r1 / (r1 - r0), -mg * r0 / (r1 - r0)};
}

}  // namespace

// ---------------------------------------------------------------------------------------
// 1. Momentum balance on periodic orbits
// ---------------------------------------------------------------------------------------

TEST_CASE("momentum balance: a period-1 table orbit with pure flights loads the floor with the weight",
          "[simulate][balance][table]") {
  // Closed form (model.md s.4): one impact every n periods exists above Gamma_n and is
  // stable below Gamma_n,PD. The run starts just after an impact of that orbit.
  struct Case {
    double e, gamma;
    int n;
  };
  for (Case c : {Case{0.5, 1.4, 1}, Case{0.3, 1.9, 1}, Case{0.5, 2.3, 2}, Case{0.8, 0.8, 1}}) {
    CAPTURE(c.e, c.gamma, c.n);
    REQUIRE(gamma_n(c.n, c.e) < c.gamma);
    REQUIRE(c.gamma < gamma_pd(c.n, c.e));
    const Design d = table_design(c.gamma, c.e);
    const Plant p = analyze(d).plant;
    const Run r = run_periodic(d, 10, 30, table_orbit_start(p, c.n, c.gamma, c.e));
    const Window w = kept_window(r);
    REQUIRE(r.summary.classification.period == 1);
    REQUIRE(r.summary.classification.cycles == c.n);
    CHECK(stick_events(r, w) == 0);
    CHECK(r.summary.contact_fraction[0] == 0.0);
    CHECK(r.summary.contact_force_peak_n[0] == 0.0);  // no sticking force, impulses only
    // 30 impacts, n periods apart: the window spans whole periods.
    CHECK(periods(r, w) == Approx(30.0 * c.n).epsilon(1e-12));
    const double rel = r.summary.contact_force_mean_n[0] / r.weight() - 1;
    INFO("|F - m g| / m g = " << rel);
    CHECK(std::fabs(rel) < 1e-9);
  }
}

TEST_CASE("momentum balance: a table orbit that chatters and sticks once a period loads the floor with the weight",
          "[simulate][balance][table][chatter]") {
  // e = 0.3, Gamma = 1.2: below Gamma_1 = 1.69 no bouncing period-1 orbit exists; a drop
  // settles on the complete-chatter orbit (impacts, a summed tail, sticking, lift-off
  // where Gamma sin(phi) = 1, once a period).
  Design d = table_design(1.2, 0.3);
  set_key(d, "init.height", "1e-7");
  validate(d);
  const Run r = run_periodic(d, 200, 60);
  const Window w = kept_window(r);
  const double K = static_cast<double>(r.summary.classification.cycles) * r.options.impacts /
                   r.summary.classification.period;
  CHECK(periods(r, w) == Approx(K).epsilon(1e-12));
  const Tails t = chatter_tails(r, w);
  REQUIRE(r.summary.chatter_impacts > 0);
  CHECK(t.count == static_cast<int>(std::lround(K)));  // one summed tail and one sticking phase a period
  CHECK(stick_events(r, w) == t.count);
  CHECK(r.summary.contact_fraction[0] > 0);
  REQUIRE(t.beside_stuck == 0);  // one foot

  const double mgW = r.weight() * w.seconds;
  const double rel = (impulse(r, w, 0) - mgW) / mgW;
  INFO("|sum F - m g| / m g = " << rel << ", tails' drift from their Newton sums " << t.drift[0] / mgW);
  CHECK(std::fabs(rel) < 1e-9);
  // The tails' drift from the Newton sums they stand for is within chatter_tolerance /
  // (1 + e) of them (module comment) ...
  CHECK(std::fabs(t.drift[0]) <= t.bound[0]);
  CHECK(t.bound[0] <= 1e-3 / (1 + 0.3) * t.credit[0]);
  // ... and not negligible here: crediting the Newton sums would miss 1e-9.
  CHECK(std::fabs(t.drift[0]) > 1e-9 * mgW);
}

TEST_CASE("momentum balance: heave-only crawler periodic orbits load the floor with the weight",
          "[simulate][balance][crawler]") {
  SECTION("alternating bouncing, no sticking (results/known_stable_points.csv: e = 0.3, 4 mV, P = 2)") {
    const Run r = run_periodic(design_of({{"contact.restitution", "0.3"}, {"drive.voltage", "0.004"}}), 300, 96);
    const Window w = kept_window(r);
    CHECK(stick_events(r, w) == 0);
    CHECK(periods(r, w) == Approx(std::round(periods(r, w))).epsilon(1e-12));
    const double sum = r.summary.contact_force_mean_n[0] + r.summary.contact_force_mean_n[1];
    // both feet strike (an alternating orbit), so the check is on a genuine sum
    CHECK(r.summary.contact_force_mean_n[0] > 0.1 * r.weight());
    CHECK(r.summary.contact_force_mean_n[1] > 0.1 * r.weight());
    INFO("|sum F - m g| / m g = " << sum / r.weight() - 1);
    CHECK(std::fabs(sum / r.weight() - 1) < 1e-9);
  }
  SECTION("both feet stuck part of the time (known_stable_points.csv: feet at L/4, 3L/4, 8 mV, P = 16)") {
    const Run r = run_periodic(
        design_of({{"contact.restitution", "0.6"}, {"feet.fractions", "0.25,0.75"}, {"drive.voltage", "0.008"}}), 300, 96);
    const Window w = kept_window(r);
    CHECK(periods(r, w) == Approx(std::round(periods(r, w))).epsilon(1e-12));
    CHECK(r.summary.contact_fraction[0] > 0);
    CHECK(r.summary.contact_fraction[1] > 0);
    const Tails t = chatter_tails(r, w);
    REQUIRE(t.count > 0);
    REQUIRE(t.beside_stuck == 0);
    const double mgW = r.weight() * w.seconds;
    const double rel = (impulse(r, w, 0) + impulse(r, w, 1) - mgW) / mgW;
    INFO("|sum F - m g| / m g = " << rel << ", tails' drift " << (t.drift[0] + t.drift[1]) / mgW);
    CHECK(std::fabs(rel) < 1e-9);
    CHECK(std::fabs(t.drift[0] + t.drift[1]) > 1e-9 * mgW);  // the Newton sums would miss it
  }
}

TEST_CASE("momentum and angular momentum balance: heave + pitch crawler periodic orbits fix each foot's mean force",
          "[simulate][balance][crawler][pitch]") {
  SECTION("pure flights (e = 0.75, 2 mV: P = 2, K = 1, found by scanning voltages; no sticking)") {
    const Run r = run_periodic(
        design_of({{"model.pitch", "true"}, {"contact.restitution", "0.75"}, {"drive.voltage", "0.002"}}), 300, 96);
    const Window w = kept_window(r);
    CHECK(stick_events(r, w) == 0);
    CHECK(periods(r, w) == Approx(std::round(periods(r, w))).epsilon(1e-12));
    const auto [f0, f1] = static_split(r);
    const double F0 = r.summary.contact_force_mean_n[0], F1 = r.summary.contact_force_mean_n[1];
    const double mg = r.weight(), r0 = r.plant.feet[0].lever_m, r1 = r.plant.feet[1].lever_m;
    INFO("sum: " << (F0 + F1) / mg - 1 << ", moment: " << (r0 * F0 + r1 * F1) / (mg * (r1 - r0)) << ", feet: "
                 << (F0 - f0) / mg << " " << (F1 - f1) / mg);
    CHECK(std::fabs((F0 + F1) / mg - 1) < 1e-9);
    CHECK(std::fabs(r0 * F0 + r1 * F1) < 1e-9 * mg * (r1 - r0));
    CHECK(std::fabs(F0 - f0) < 1e-9 * mg);
    CHECK(std::fabs(F1 - f1) < 1e-9 * mg);
    // the levers are unequal, so the split is not half and half (the check can tell)
    CHECK(std::fabs(f0 - f1) > 0.05 * mg);
  }
  SECTION("chattering and sticking (known_stable_points.csv: e = 0.3, 4 mV, P = 16)") {
    const Run r = run_periodic(
        design_of({{"model.pitch", "true"}, {"contact.restitution", "0.3"}, {"drive.voltage", "0.004"}}), 300, 96);
    const Window w = kept_window(r);
    CHECK(periods(r, w) == Approx(std::round(periods(r, w))).epsilon(1e-12));
    const Tails t = chatter_tails(r, w);
    REQUIRE(t.count > 0);
    REQUIRE(t.beside_stuck == 0);
    // Each foot's mean is the static split (the two balance equations are invertible),
    // summed tails included; their drift from the Newton sums is bounded as in the module comment.
    const auto [f0, f1] = static_split(r);
    const double mg = r.weight(), W = w.seconds;
    const double d0 = r.summary.contact_force_mean_n[0] - f0, d1 = r.summary.contact_force_mean_n[1] - f1;
    INFO("foot 0: " << d0 / mg << " (tails' drift " << t.drift[0] / W / mg << "); foot 1: " << d1 / mg
                    << " (tails' drift " << t.drift[1] / W / mg << ")");
    CHECK(std::fabs(d0) < 1e-9 * mg);
    CHECK(std::fabs(d1) < 1e-9 * mg);
    for (int i : {0, 1}) CHECK(std::fabs(t.drift[i]) <= t.bound[i]);
  }
}

TEST_CASE("impulse-momentum theorem on a kept window that is not periodic", "[simulate][balance]") {
  // No periodicity needed: sum J = m g W + m dY', sum r J = I dtheta' (module comment).
  struct Case {
    const char* name;
    Design design;
    std::int64_t transient, impacts;
  };
  std::vector<Case> cases;
  cases.push_back({"table e = 0.5, Gamma = 3.0 from a drop", table_design(3.0, 0.5), 5, 200});
  cases.push_back({"nominal crawler, heave-only", Design{}, 5, 200});
  cases.push_back({"nominal crawler, heave + pitch", design_of({{"model.pitch", "true"}}), 5, 200});
  cases.push_back({"crawler, pitch, 5 mV, e = 0.3, from the release (chatters)",
                   design_of({{"model.pitch", "true"}, {"contact.restitution", "0.3"}, {"drive.voltage", "0.005"}}), 0, 150});
  for (const Case& c : cases) {
    CAPTURE(c.name);
    SimulateOptions o;
    o.transient = c.transient;
    o.impacts = c.impacts;
    const Run r = run(c.design, o);
    REQUIRE(r.summary.kept == c.impacts);
    const Window w = kept_window(r);
    const Tails t = chatter_tails(r, w);
    if (std::string(c.name).find("chatters") != std::string::npos) CHECK(t.count > 0);  // tails are exercised
    const double m = r.plant.body.mass_kg, mgW = r.weight() * w.seconds;
    const double dP = m * (w.end.body.velocity - w.start.body.velocity);
    double sum = 0, moment = 0;
    for (int i = 0; i < static_cast<int>(r.plant.feet.size()); ++i) {
      const double lever = r.plant.feet[static_cast<std::size_t>(i)].lever_m;
      sum += impulse(r, w, i);
      moment += lever * impulse(r, w, i);
    }
    INFO("momentum residual / m g W = " << (sum - mgW - dP) / mgW << ", m dY' / m g W = " << dP / mgW);
    CHECK(std::fabs(sum - mgW - dP) < 1e-9 * mgW);
    // the window does not return to its start: the theorem, not the weight, is what holds
    CHECK(std::fabs(dP) > 1e-6 * mgW);
    if (pitch_of(c.design)) {
      const double lever = r.plant.feet[1].lever_m - r.plant.feet[0].lever_m;
      const double dL = r.plant.body.pitch_inertia_kgm2 * (w.end.body.pitch_rate - w.start.body.pitch_rate);
      INFO("angular residual / (m g W (r1 - r0)) = " << (moment - dL) / (mgW * lever));
      CHECK(std::fabs(moment - dL) < 1e-9 * mgW * lever);
    }
  }
}

TEST_CASE("a chatter tail beside a stuck foot is shared between the feet through the Delassus matrix",
          "[simulate][balance][pitch][chatter]") {
  // No drive (V = 0) and feet near the ends (x/L = 0.05, 0.95, so the Delassus coupling
  // w01 = 1/m + r0 r1 / I < 0: an impact on one foot presses the other into the floor).
  // Released at rest and tilted, the body lands on one foot, chatters, sticks, rocks onto
  // the other, which strikes with the first still stuck and chatters beside it; then it
  // rests on both. With no drive every gap acceleration is constant between events, so
  // every summed tail is exact (delta = 0), and the body starts and ends at rest:
  //     sum_i F_i = m g,   sum_i r_i F_i = 0   (to rounding).
  // With foot j stuck during the tail, each bounce is a two-contact Newton impact in
  // which j stays on the floor, so the tail's impulses are
  //     (1 + e)/(1 - e) v W_SS^-1 e_i,  S = {i, j}:
  // foot i takes w_jj / det v (1 + e)/(1 - e) (not v (1 + e)/(1 - e) / w_ii) and foot j
  // takes -w_ij / det v (1 + e)/(1 - e) (not 0), det = w_ii w_jj - w_ij^2. Crediting it
  // all to foot i with 1 / w_ii (as simulate once did) misses the total by -3.6e-3 m g
  // over these 1000 periods.
  const Design d = design_of({{"model.pitch", "true"},
                              {"contact.restitution", "0.5"},
                              {"drive.voltage", "0"},
                              {"feet.fractions", "0.05,0.95"},
                              {"init.height", "2e-6"},
                              {"init.pitch", "-1e-4"}});
  SimulateOptions o;
  o.transient = 0;
  o.impacts = 50;
  o.max_periods = 1000;
  const Run r = run(d, o);
  const Window w = kept_window(r);
  REQUIRE(r.summary.classification.motion == MotionClass::resting);
  REQUIRE(r.summary.final_state.contact[0] == FootContact::stuck);
  REQUIRE(r.summary.final_state.contact[1] == FootContact::stuck);
  const Tails t = chatter_tails(r, w);
  REQUIRE(t.beside_stuck > 0);  // the case in question does occur
  CHECK(t.drift[0] == 0.0);     // no drive: the tails are exact sums
  CHECK(t.drift[1] == 0.0);
  REQUIRE(w.start.body.velocity == 0.0);
  REQUIRE(w.end.body.velocity == Approx(0).margin(1e-15));
  const double mg = r.weight(), F0 = r.summary.contact_force_mean_n[0], F1 = r.summary.contact_force_mean_n[1];
  const double r0 = r.plant.feet[0].lever_m, r1 = r.plant.feet[1].lever_m;
  INFO("sum F / m g - 1 = " << (F0 + F1) / mg - 1 << ", (r0 F0 + r1 F1) / (m g (r1 - r0)) = "
                            << (r0 * F0 + r1 * F1) / (mg * (r1 - r0)));
  CHECK(std::fabs((F0 + F1) / mg - 1) < 1e-9);
  CHECK(std::fabs(r0 * F0 + r1 * F1) < 1e-9 * mg * (r1 - r0));
}

// ---------------------------------------------------------------------------------------
// 2. Other contracts of simulate()
// ---------------------------------------------------------------------------------------

// A ball dropped from 1 nm onto a table with Gamma = 0.8 < 1, e = 0.5: it comes to rest
// and rides the table for the rest of the run (the two resting-table tests below).
constexpr double resting_table_gamma = 0.8;
Run resting_table_run() {
  Design d = table_design(resting_table_gamma, 0.5);
  set_key(d, "init.height", "1e-9");
  validate(d);
  SimulateOptions o;
  o.transient = 50;
  o.impacts = 50;
  return run(d, o);
}

TEST_CASE("a body released at rest below Gamma = 1 comes to rest on the table and carries its weight",
          "[simulate][rest][table]") {
  // A resting ball never leaves a table with Gamma < 1 (model.md s.4). The run reaches its
  // time bound (1e8 periods) within the transient, so the window is the stretch since the
  // last event, all of it stuck: N = m (g + s'') = m g (1 - Gamma sin phi).
  const double gamma = resting_table_gamma;
  const Run r = resting_table_run();
  const Window w = kept_window(r);
  const SimulationSummary& s = r.summary;
  CHECK(s.classification.motion == MotionClass::resting);
  CHECK(s.end == RunEnd::horizon);
  CHECK(s.kept == 0);
  CHECK(s.final_state.contact[0] == FootContact::stuck);
  CHECK(s.contact_fraction[0] == Approx(1.0).epsilon(1e-12));
  // The mean of m g (1 - Gamma sin phi) over W: m g + m (s'(end) - s'(start)) / W, within
  // 2 A omega m / W = 2 Gamma m g / (omega W) (2.5e-9 relative here) of the weight...
  const double mg = r.weight(), om = r.omega();
  CHECK(std::fabs(s.contact_force_mean_n[0] - mg) <= 2 * gamma * mg / (om * w.seconds) + 1e-12 * mg);
  // ... and exactly the momentum theorem (the ball rides the table: Y' = s').
  const double dP = r.plant.body.mass_kg * (w.end.body.velocity - w.start.body.velocity);
  CHECK(std::fabs(s.contact_force_mean_n[0] * w.seconds - mg * w.seconds - dP) < 1e-12 * mg * w.seconds);
  // The window spans 1e8 periods, so the force reaches its maximum m g (1 + Gamma).
  CHECK(s.contact_force_peak_n[0] == Approx(mg * (1 + gamma)).epsilon(1e-12));
}

TEST_CASE("a tilted body released at rest comes to rest on both feet with the static split of its weight",
          "[simulate][rest][pitch]") {
  // No drive; the body rocks onto both feet and rests there (horizon within the
  // transient): each foot carries the static share F0 = m g r1 / (r1 - r0), F1 = -m g r0 / (r1 - r0).
  for (const char* feet : {"0.05,0.95", "0.2,0.7"}) {
    CAPTURE(feet);
    const Design d = design_of({{"model.pitch", "true"},
                                {"contact.restitution", "0.5"},
                                {"drive.voltage", "0"},
                                {"feet.fractions", feet},
                                {"init.height", "2e-6"},
                                {"init.pitch", "-1e-4"}});
    SimulateOptions o;
    o.transient = 1000;
    o.impacts = 50;
    o.max_periods = 100000;
    const Run r = run(d, o);
    const SimulationSummary& s = r.summary;
    REQUIRE(s.classification.motion == MotionClass::resting);
    CHECK(s.contact_fraction[0] == Approx(1.0).epsilon(1e-12));
    CHECK(s.contact_fraction[1] == Approx(1.0).epsilon(1e-12));
    const auto [f0, f1] = static_split(r);
    CHECK(s.contact_force_mean_n[0] == Approx(f0).epsilon(1e-12));
    CHECK(s.contact_force_mean_n[1] == Approx(f1).epsilon(1e-12));
    CHECK(s.contact_force_peak_n[0] == Approx(f0).epsilon(1e-12));  // constant forces
    CHECK(s.contact_force_peak_n[1] == Approx(f1).epsilon(1e-12));
  }
}

TEST_CASE("the kept window: the transient is honoured, kept equals impacts, the section is the event stream's",
          "[simulate][window]") {
  // A chattering table run (impacts, summed tails, sticking, lift-offs) from a drop, and
  // a nominal crawler run; transients at odd counts, and none.
  struct Case {
    const char* name;
    Design design;
    std::int64_t transient, impacts;
  };
  Design chatter = table_design(1.2, 0.3);
  set_key(chatter, "init.height", "1e-7");
  validate(chatter);
  std::vector<Case> cases{{"table chatter", chatter, 37, 50},
                          {"table chatter, no transient", chatter, 0, 20},
                          {"nominal crawler, pitch", design_of({{"model.pitch", "true"}}), 23, 40}};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    SimulateOptions o;
    o.transient = c.transient;
    o.impacts = c.impacts;
    const Run r = run(c.design, o);
    const SimulationSummary& s = r.summary;
    const auto& ev = r.tape.events;
    CHECK(s.end == RunEnd::observer);
    CHECK(s.kept == c.impacts);  // the run completes
    // The stream: points are impacts and sticks; the section also lists lift-offs.
    std::vector<std::size_t> points;
    for (std::size_t k = 0; k < ev.size(); ++k)
      if (is_point(ev[k])) points.push_back(k);
    REQUIRE(points.size() == static_cast<std::size_t>(c.transient + c.impacts));  // it stopped on the last one
    CHECK(points.back() == ev.size() - 1);
    // The first kept point is the (transient + 1)-th point of the stream.
    const std::size_t first = points[static_cast<std::size_t>(c.transient)];
    auto kept_point = std::find_if(s.section.begin(), s.section.end(),
                                   [](const SectionPoint& q) { return q.kind != EventKind::liftoff; });
    REQUIRE(kept_point != s.section.end());
    CHECK(kept_point->time.cycle == ev[first].time.cycle);
    CHECK(kept_point->time.phase == ev[first].time.phase);
    CHECK(kept_point->velocity == ev[first].velocity_before);
    // The whole section is the stream's section events after the transient-th point.
    const std::size_t from = c.transient == 0 ? 0 : points[static_cast<std::size_t>(c.transient - 1)] + 1;
    std::vector<const Event*> expected;
    for (std::size_t k = from; k < ev.size(); ++k)
      if (is_section(ev[k])) expected.push_back(&ev[k]);
    REQUIRE(s.section.size() == expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      CHECK(s.section[k].kind == expected[k]->kind);
      CHECK(s.section[k].foot == expected[k]->foot);
      CHECK(s.section[k].time.cycle == expected[k]->time.cycle);
      CHECK(s.section[k].time.phase == expected[k]->time.phase);
    }
    // Counts of the whole run.
    std::int64_t impacts = 0, chatter_impacts = 0;
    for (const Event& e : ev) {
      impacts += e.kind == EventKind::impact;
      chatter_impacts += e.chatter_impacts;
    }
    CHECK(s.events == static_cast<std::int64_t>(ev.size()));
    CHECK(s.impacts == impacts);
    CHECK(s.chatter_impacts == chatter_impacts);
    if (std::string(c.name).rfind("table chatter", 0) == 0) {
      CHECK(chatter_impacts > 0);
      CHECK(std::any_of(s.section.begin(), s.section.end(),
                        [](const SectionPoint& q) { return q.kind == EventKind::liftoff; }));
    }
    CHECK(s.simulated_s == ev.back().time.seconds(r.omega()));
  }
}

TEST_CASE("period-1 table orbit: max_height_m is the closed-form apex and simulated_s the time of the last impact",
          "[simulate][table]") {
  // Just after an impact at phase phi* the ball (height = the table's A sin phi*) leaves
  // at v = n pi g / omega, so its apex is A sin(phi*) + v^2 / (2 g); the run starts on the
  // orbit at t = phi* / omega and stops at the (transient + impacts)-th impact, n periods
  // apart: t_end = (phi* + 2 pi n (transient + impacts)) / omega.
  struct Case {
    double e, gamma;
    int n;
  };
  for (Case c : {Case{0.5, 1.4, 1}, Case{0.5, 2.3, 2}, Case{0.8, 0.8, 1}}) {
    CAPTURE(c.e, c.gamma, c.n);
    const Design d = table_design(c.gamma, c.e);
    const Plant p = analyze(d).plant;
    SimulateOptions o;
    o.transient = 7;
    o.impacts = 12;
    o.initial = table_orbit_start(p, c.n, c.gamma, c.e);
    const Run r = run(d, o);
    REQUIRE(r.summary.classification.motion == MotionClass::periodic);
    const double om = p.omega_rad_s, g = p.gravity, A = p.feet[0].amplitude_m;
    const double phi = std::acos(gamma_n(c.n, c.e) / c.gamma), v = c.n * pi * g / om;
    const double apex = A * std::sin(phi) + v * v / (2 * g);
    CHECK(r.summary.max_height_m == Approx(apex).epsilon(1e-9));
    const double t_end = (phi + 2 * pi * c.n * static_cast<double>(o.transient + o.impacts)) / om;
    CHECK(r.summary.simulated_s == Approx(t_end).epsilon(1e-12));
    CHECK(r.summary.simulated_s == r.tape.events.back().time.seconds(om));
  }
}

TEST_CASE("max_height_m counts the body's rise while a foot is stuck: a resting ball rides to the table's crest",
          "[simulate][rest][table]") {
  // A ball at rest on a table with Gamma < 1 rides it, Y = s = A sin(phi), for the whole
  // window (1e8 periods): the highest body position in the window is the crest A (not
  // the height at the sticking event, -6.4e-11 m against A = 2.2e-10 m before the stuck
  // intervals were counted).
  const Run r = resting_table_run();
  REQUIRE(r.summary.classification.motion == MotionClass::resting);
  REQUIRE(r.summary.contact_fraction[0] == Approx(1.0).epsilon(1e-12));
  CHECK(r.summary.max_height_m == Approx(r.plant.feet[0].amplitude_m).epsilon(1e-9));
}

TEST_CASE("max_pitch_rad is the largest pitch of the run, and 0 heave-only", "[simulate]") {
  // Between events the pitch is linear in time in flight; on a stuck foot its extreme
  // can lie inside the interval (the tests at the end of this file), but at the nominal
  // drive the body sticks only in short stretches and the largest magnitude over the
  // window is reached at an event: with no transient, at the initial state or an event.
  for (const char* pitch : {"false", "true"}) {
    CAPTURE(pitch);
    Design d;
    set_key(d, "model.pitch", pitch);
    set_key(d, "init.height", "13.75e-6");
    set_key(d, "init.pitch", "1e-4");
    validate(d);
    const BeamResponse beam = analyze(d);
    SimulateOptions o;
    o.transient = 0;
    o.impacts = 40;
    o.stability = false;
    double largest = std::string(pitch) == "true" ? std::fabs(d.init.pitch) : 0.0;
    const SimulationSummary s = simulate(d, beam, o, [&largest](const Event& ev) {
      largest = std::max(largest, std::fabs(ev.state.body.pitch));
    });
    REQUIRE(s.kept == 40);
    if (std::string(pitch) == "false") {
      CHECK(s.max_pitch_rad == 0.0);
    } else {
      CHECK(s.max_pitch_rad > 1e-4);  // impacts off the centre of mass spin the body
      CHECK(s.max_pitch_rad == Approx(largest).epsilon(1e-12));
    }
  }
}

TEST_CASE("heave-only feet that touch together share a chatter tail as they share its Newton impacts",
          "[simulate][balance][chatter]") {
  // Two feet at the same place move alike, so every contact is both feet at once: a
  // two-contact Newton impact with a singular Delassus matrix (every entry 1/m), whose
  // minimum-norm solution gives each foot half, and chatter tails summed with the pair
  // bouncing together. The tails must split the same way: on a periodic orbit (4 mV,
  // e = 0.5: P = 13, with summed tails) each foot carries exactly half the weight.
  // (Crediting a whole tail to one foot made the two means differ by about 3e-4 of m g.)
  const Design d = design_of({{"feet.positions", "0.008,0.008"}, {"drive.voltage", "0.004"}, {"contact.restitution", "0.5"}});
  const Run r = run_periodic(d, 100, 200);
  REQUIRE(r.summary.chatter_impacts > 0);  // tails were summed
  const double mg = r.weight(), F0 = r.summary.contact_force_mean_n[0], F1 = r.summary.contact_force_mean_n[1];
  INFO("F0 / m g = " << F0 / mg << ", F1 / m g = " << F1 / mg);
  CHECK(std::fabs((F0 + F1) / mg - 1) < 1e-9);
  CHECK(std::fabs(F0 - F1) < 1e-12 * mg);
}

// ---------------------------------------------------------------------------------------
// Out of the model: heave + pitch past the small-angle bound (classify.hpp)
// ---------------------------------------------------------------------------------------

namespace {

// The nominal crawler with pitch, released as in results/nominal (thesis Paper I):
// results/nominal/pitch_e*.json reach 3-110 rad of pitch.
Design nominal_pitch() {
  return design_of({{"model.pitch", "true"}, {"contact.restitution", "0.6"}, {"init.height", "13.75e-6"}});
}
// A low-drive orbit that chatters and sticks, with tiny pitch (results/known_stable_points.csv).
Design low_drive_pitch() {
  return design_of({{"model.pitch", "true"}, {"contact.restitution", "0.3"}, {"drive.voltage", "0.004"}});
}

SimulationSummary summary_of(const Design& d, std::int64_t transient, std::int64_t impacts, bool stability,
                             double small_angle_limit = ClassifyOptions{}.small_angle_limit_rad) {
  SimulateOptions o;
  o.transient = transient;
  o.impacts = impacts;
  o.stability = stability;
  o.classify.small_angle_limit_rad = small_angle_limit;
  return simulate(d, analyze(d), o);
}

// The largest |theta| along the rigid engine's own trajectory over the first `events`
// events: every event state, and n - 1 samples inside every interval with a foot stuck
// (the engine advanced from the interval's start to a horizon inside it). A summed
// chatter tail is left to its end points. `at_events`: the largest at events alone.
double sampled_max_pitch(const Design& d, std::int64_t events, int n, double& at_events) {
  const RigidEngine engine = make_rigid_engine(d, analyze(d));
  const ContactSystem& sys = engine.system();
  State st = initial_state(d, sys);
  const SimTime horizon{st.time.cycle + 100'000'000, st.time.phase};
  at_events = std::fabs(st.body.pitch);
  double inside = 0;
  for (std::int64_t k = 0; k < events; ++k) {
    const State from = st;
    const Event ev = engine.advance(st, horizon);
    if (ev.kind == EventKind::horizon) break;
    at_events = std::max(at_events, std::fabs(st.body.pitch));
    if (sys.stuck_set(from) == 0 || (ev.kind == EventKind::stick && ev.chatter_impacts > 0)) continue;
    const double dt = ev.time.seconds_since(from.time, sys.omega);
    for (int j = 1; j < n; ++j) {
      State probe = from;
      if (engine.advance(probe, from.time.advanced(dt * j / n, sys.omega)).kind == EventKind::horizon)
        inside = std::max(inside, std::fabs(probe.body.pitch));
    }
  }
  return std::max(inside, at_events);
}

}  // namespace

TEST_CASE("the nominal crawler with pitch is out_of_model: its pitch passes the small-angle bound",
          "[simulate][pitch]") {
  const Design d = nominal_pitch();
  const SimulationSummary s = summary_of(d, 50, 50, true);
  CHECK(s.classification.motion == MotionClass::out_of_model);
  CHECK(s.classification.period == 0);
  CHECK(s.classification.cycles == 0);
  CHECK(s.classification.options.small_angle_limit_rad == 0.1);
  CHECK(s.max_pitch_run_rad > s.classification.options.small_angle_limit_rad);
  CHECK(s.max_pitch_run_rad > 1.0);  // radians: the body tumbles in the small-angle equations
  CHECK(s.max_pitch_run_rad >= s.max_pitch_rad);
  // What the equations did is kept apart, and the stability analysis still ran on it.
  CHECK(s.equations.motion != MotionClass::out_of_model);
  CHECK(s.lyapunov.computed);
  CHECK(s.kept == 50);
}

TEST_CASE("a low-drive pitch orbit with tiny pitch stays periodic, a bound below its pitch makes it out_of_model",
          "[simulate][pitch]") {
  const Design d = low_drive_pitch();
  const SimulationSummary s = summary_of(d, 300, 100, true);
  REQUIRE(s.classification.motion == MotionClass::periodic);
  CHECK(s.classification.period == 16);  // results/known_stable_points.csv
  CHECK(s.classification.cycles == 1);
  CHECK(s.equations.motion == MotionClass::periodic);
  CHECK(s.max_pitch_run_rad > 0);
  CHECK(s.max_pitch_run_rad < 0.1);
  CHECK(s.max_pitch_rad <= s.max_pitch_run_rad);  // the release transient pitches most
  REQUIRE(s.floquet.computed);

  // The bound is really used: halve it below the run's pitch and the same run is out of
  // the model, its equations' orbit and stability untouched.
  const SimulationSummary t = summary_of(d, 300, 100, true, 0.5 * s.max_pitch_run_rad);
  CHECK(t.classification.motion == MotionClass::out_of_model);
  CHECK(t.classification.period == 0);
  CHECK(t.classification.options.small_angle_limit_rad == 0.5 * s.max_pitch_run_rad);
  CHECK(t.max_pitch_run_rad == s.max_pitch_run_rad);
  CHECK(t.equations.motion == MotionClass::periodic);
  CHECK(t.equations.period == 16);
  CHECK(t.equations.cycles == 1);
  CHECK(t.floquet.computed);
  CHECK(t.floquet.max_modulus == s.floquet.max_modulus);
  CHECK(t.lyapunov.per_point == s.lyapunov.per_point);
  // A bound at the run's pitch exactly is not passed.
  CHECK(summary_of(d, 300, 100, false, s.max_pitch_run_rad).classification.motion == MotionClass::periodic);
}

TEST_CASE("heave-only runs are never out_of_model, however tight the bound", "[simulate][pitch]") {
  const Design heave = design_of({{"contact.restitution", "0.6"}, {"init.height", "13.75e-6"}, {"init.pitch", "0.05"}});
  const Design table = table_design(1.4, 0.5);
  for (const Design* d : {&heave, &table}) {
    const SimulationSummary s = summary_of(*d, 50, 50, true, 1e-300);
    CHECK(s.classification.motion != MotionClass::out_of_model);
    CHECK(s.classification.motion == s.equations.motion);
    CHECK(s.max_pitch_run_rad == 0.0);  // init.pitch is a heave + pitch key only
    CHECK(s.max_pitch_rad == 0.0);
  }
}

TEST_CASE("max_pitch_run_rad is the largest |theta| of the whole run, transient included", "[simulate][pitch]") {
  // Against the engine's own trajectory sampled inside every stuck interval: nothing it
  // reaches is missed, and the transient counts (the low-drive orbit pitches most on
  // its way in).
  for (const Design& d : {nominal_pitch(), low_drive_pitch()}) {
    const SimulationSummary s = summary_of(d, 300, 100, false);
    double at_events = 0;
    const double sampled = sampled_max_pitch(d, s.events, 16, at_events);
    CHECK(s.max_pitch_run_rad >= sampled);
    CHECK(s.max_pitch_run_rad == Approx(sampled).epsilon(1e-12));
    CHECK(s.max_pitch_run_rad >= s.max_pitch_rad);
  }
}

TEST_CASE("max pitch inside a stuck interval: theta' reversing on one stuck foot, and the rocking of both",
          "[simulate][pitch]") {
  // One foot stuck with no drive, the other just clear of the floor (theta_0 = -1e-6
  // rad) and the body turning away from it at w: theta'' = r N / I_G with N = m_eff g
  // (m_eff = 1 / (1/m + r^2/I_G)) turns it back, so theta dips to theta_0 - w^2 / (2 a),
  // a = r m_eff g / I_G, before the other foot lands at theta = 0. Pitch at events alone
  // would miss the dip.
  const Design d = design_of({{"model.pitch", "true"}, {"contact.restitution", "0.5"}, {"drive.voltage", "0"}});
  const BeamResponse beam = analyze(d);
  const ContactSystem sys = contact_system(d, beam);
  const int i = 1;  // the leading foot; theta'' has the sign of its lever
  const double w = sys.lever[i] > 0 ? -1.0 : 1.0, theta0 = w * 1e-6;  // rad/s, rad: turning away
  State st;
  st.contact[static_cast<std::size_t>(i)] = FootContact::stuck;
  st.body.pitch = theta0;
  st.body.pitch_rate = w;
  st.body.height = -sys.lever[i] * theta0;  // g_i = 0 (no drive: u = 0)
  st.body.velocity = -sys.lever[i] * w;     // g_i' = 0
  REQUIRE(sys.gap(st, 1 - i) > 0);
  SimulateOptions o;
  o.transient = 0;
  o.impacts = 3;
  o.stability = false;
  o.initial = st;
  Tape tape;
  const SimulationSummary s = simulate(d, beam, o, tape.tap());
  REQUIRE(tape.events.size() >= 2);
  double at_events = 0;
  for (const Event& ev : tape.events) at_events = std::max(at_events, std::fabs(ev.state.body.pitch));
  const double a = std::fabs(sys.lever[i]) * sys.effective_mass(i) * sys.gravity / sys.inertia;
  const double dip = std::fabs(theta0) + w * w / (2 * a);
  CHECK(tape.events[0].foot == 1 - i);  // the other foot lands first, at theta ~ 0
  CHECK(std::fabs(tape.events[0].state.body.pitch) < 1e-2 * dip);
  CHECK(at_events < 0.5 * dip);  // no event of the run comes near the dip
  CHECK(s.max_pitch_run_rad == Approx(dip).epsilon(1e-9));
  CHECK(s.max_pitch_rad == s.max_pitch_run_rad);
  // The gap g_i = Y + r_i theta stays 0, so the body rises to Y = |r_i| dip meanwhile
  // (Y'' = -g + N / m: a quadratic in time), far above every event's height.
  double highest_event = st.body.height;
  for (const Event& ev : tape.events) highest_event = std::max(highest_event, ev.state.body.height);
  CHECK(highest_event < 0.5 * std::fabs(sys.lever[i]) * dip);
  CHECK(s.max_height_m == Approx(std::fabs(sys.lever[i]) * dip).epsilon(1e-9));

  // Both feet stuck (a tilted body comes to rest on them): theta = (u_1 - u_0) / (r_0 - r_1)
  // rocks with the feet, amplitude |A_1 e^(i psi_1) - A_0 e^(i psi_0)| / |r_0 - r_1|,
  // reached within the kept window (the resting stretch, 1e5 periods) if not at an event.
  const Design rest = design_of({{"model.pitch", "true"},
                                 {"contact.restitution", "0.5"},
                                 {"drive.voltage", "1e-3"},
                                 {"init.height", "2e-6"},
                                 {"init.pitch", "-1e-4"}});
  SimulateOptions ro;
  ro.transient = 1000;
  ro.impacts = 50;
  ro.max_periods = 100000;
  ro.stability = false;
  const BeamResponse rb = analyze(rest);
  const SimulationSummary r = simulate(rest, rb, ro);
  REQUIRE(r.classification.motion == MotionClass::resting);
  const FootMotion& f0 = rb.plant.feet[0];
  const FootMotion& f1 = rb.plant.feet[1];
  const double rock = std::abs(std::polar(f1.amplitude_m, f1.phase_rad) - std::polar(f0.amplitude_m, f0.phase_rad)) /
                      std::fabs(f0.lever_m - f1.lever_m);
  CHECK(r.max_pitch_rad == Approx(rock).epsilon(1e-9));
  // and the centre of mass with them, Y = (r_1 u_0 - r_0 u_1) / (r_0 - r_1).
  const double heave = std::abs(f1.lever_m * std::polar(f0.amplitude_m, f0.phase_rad) -
                                f0.lever_m * std::polar(f1.amplitude_m, f1.phase_rad)) /
                       std::fabs(f0.lever_m - f1.lever_m);
  CHECK(r.max_height_m == Approx(heave).epsilon(1e-9));
}

TEST_CASE("max_height_m is the highest point of the engine's own trajectory, stuck stretches included",
          "[simulate][pitch]") {
  // Against the trajectory over the kept window sampled inside every interval (the engine
  // advanced from the interval's start to a horizon inside it), flights and stuck
  // stretches alike: the closed forms miss nothing the samples reach, and exceed them by
  // no more than samples dt / n apart can miss (a curvature of at most g + max N / m).
  // Both orbits peak while stuck, above every event: the low-drive pitch orbit, and the
  // heave-only crawler at the thesis' amplitude and 0.3 mV (Gamma 0.018) rocking from
  // foot to foot, which rides each up to its crest.
  const Design rocking = design_of({{"drive.amplitude_scale", "0.17454867847972394"},
                                    {"drive.voltage", "3e-4"},
                                    {"contact.restitution", "0.5"}});
  for (const Design& d : {low_drive_pitch(), rocking}) {
    CAPTURE(pitch_of(d));
    SimulateOptions o;
    o.transient = 300;
    o.impacts = 100;
    const Run r = run(d, o);
    REQUIRE(r.summary.classification.motion == MotionClass::periodic);
    const Window w = kept_window(r);
    const RigidEngine engine = make_rigid_engine(d, analyze(d));
    const ContactSystem& sys = engine.system();
    State st = r.initial;
    const SimTime horizon{st.time.cycle + 100'000'000, st.time.phase};
    double at_events = w.start.body.height, sampled = at_events, stuck_top = -HUGE_VAL, slack = 0;
    constexpr int n = 32;
    for (std::size_t k = 0; k < w.last; ++k) {
      const State from = st;
      const Event ev = engine.advance(st, horizon);
      REQUIRE(ev.kind == r.tape.events[k].kind);  // the run's own events
      if (static_cast<std::ptrdiff_t>(k) <= w.first) continue;
      at_events = std::max(at_events, st.body.height);
      if (ev.kind == EventKind::stick && ev.chatter_impacts > 0) continue;  // a summed tail: its ends
      const double dt = ev.time.seconds_since(from.time, sys.omega);
      double inside = -HUGE_VAL;
      for (int j = 1; j < n; ++j) {
        State probe = from;
        if (engine.advance(probe, from.time.advanced(dt * j / n, sys.omega)).kind == EventKind::horizon)
          inside = std::max(inside, probe.body.height);
      }
      if (sys.stuck_set(from) != 0) stuck_top = std::max(stuck_top, inside);
      sampled = std::max(sampled, inside);
      slack = std::max(slack, 3 * sys.gravity * (dt / n) * (dt / n));
    }
    sampled = std::max(sampled, at_events);
    INFO("max_height_m " << r.summary.max_height_m << ", sampled " << sampled << " (stuck " << stuck_top
                         << "), at events " << at_events);
    CHECK(stuck_top > at_events);  // what the heights at events alone would miss
    CHECK(r.summary.max_height_m >= sampled);
    CHECK(r.summary.max_height_m <= sampled + slack);
  }
}
