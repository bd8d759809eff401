// The compliant-contact engine: isolated impacts against the one-impact theory, the
// static indentation, the rigid limit on the table's period-1 orbit (with its measured
// convergence rate), the force bookkeeping against the momentum balance, a graze hidden
// between dense-output samples during another foot's contact, and the simulate()
// dispatch.
#include "catch_compat.hpp"
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gallop/beam/beam.hpp"
#include "gallop/engine/compliant_engine.hpp"
#include "gallop/engine/engine_factory.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/bench/engine_bench.hpp"
#include "gallop/engine/hertz_contact.hpp"
#include "gallop/engine/rigid_engine.hpp"
#include "gallop/engine/run.hpp"
#include "gallop/analysis/simulate.hpp"
#include "kept_window.hpp"

using namespace gallop;

namespace {

constexpr double pi = std::numbers::pi;
constexpr double g0 = 9.80665;

// The nominal crawler on a compliant floor with the drive off, dropped from 0.3 um.
Design crawler_at_rest(bool pitch) {
  Design d;
  d.contact.model = ContactModel::compliant;
  d.model.pitch = pitch;
  d.drive.voltage = 0;
  d.init.height = 0.3e-6;
  return d;
}

// One foot that does not move, under no gravity: an isolated impact.
Plant still_foot(double mass) {
  Plant p;
  p.omega_rad_s = 2 * pi * 50;
  p.gravity = 0;
  p.body.mass_kg = mass;
  FootMotion f;
  p.feet.push_back(f);
  return p;
}

// The bouncing-ball table (model.md s.4): one foot, lever 0, u = A sin(omega t + pi).
Plant table(double gamma, double hz, double mass) {
  Plant p;
  p.omega_rad_s = 2 * pi * hz;
  p.gravity = g0;
  p.body.mass_kg = mass;
  FootMotion f;
  f.amplitude_m = gamma * g0 / (p.omega_rad_s * p.omega_rad_s);
  f.phase_rad = pi;
  f.gamma = gamma;
  p.feet.push_back(f);
  return p;
}

// Least-squares slope of log y against log x.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(std::fabs(y[i]));
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST_CASE("an isolated impact rebounds with the declared e", "[compliant]") {
  const Plant p = still_foot(1e-3);
  for (int k = 0; k <= 17; ++k) {
    const double e = 0.1 + 0.05 * k;
    CompliantOptions o;
    o.stiffness = 1e9;
    const CompliantEngine eng(ContactSystem(p, false, e), o);
    State s;
    s.body.height = 1e-6;
    s.body.velocity = -0.1;
    const SimTime never{1'000'000, 0.0};
    const Event on = eng.advance(s, never);
    REQUIRE(on.kind == EventKind::impact);
    CHECK(on.velocity_before == Approx(-0.1).epsilon(1e-12));
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(s.approach_speed[0] == Approx(0.1).epsilon(1e-12));
    const Event off = eng.advance(s, never);
    REQUIRE(off.kind == EventKind::liftoff);
    CHECK(s.contact[0] == FootContact::free);
    CHECK(off.velocity_after / 0.1 == Approx(e).margin(1e-3));
    CHECK(off.velocity_after / 0.1 == Approx(e).margin(1e-6));  // in fact much better
    // Impulse of the contact = momentum change; contact time = the one-impact theory.
    CHECK(off.impulse[0] == Approx(1e-3 * (0.1 + off.state.body.velocity)).epsilon(1e-7));
    const Impact th = single_impact(1e-3, HertzLaw{1e9, eng.chi()}, 0.1);
    CHECK(off.time.seconds_since(on.time, p.omega_rad_s) == Approx(th.contact_time).epsilon(1e-6));
    CHECK(off.peak_force[0] > 0);
    // Gone for good: no gravity, no further contact.
    CHECK(eng.advance(s, SimTime{10, 0.0}).kind == EventKind::horizon);
  }
}

TEST_CASE("elastic contact time matches Hertz' 3.218 (m^2/(K^2 v0))^(1/5)", "[compliant]") {
  const Plant p = still_foot(2e-3);
  for (double v0 : {0.01, 0.3}) {
    CompliantOptions o;
    o.chi = 0.0;  // elastic
    o.stiffness = 3e8;
    const CompliantEngine eng(ContactSystem(p, false, 0.5), o);
    State s;
    s.body.height = 1e-7;
    s.body.velocity = -v0;
    const SimTime never{1'000'000, 0.0};
    const Event on = eng.advance(s, never);
    const Event off = eng.advance(s, never);
    const double tc = off.time.seconds_since(on.time, p.omega_rad_s);
    CHECK(tc == Approx(elastic_contact_time(2e-3, 3e8, v0)).epsilon(1e-6));
    CHECK(tc == Approx(3.218 * std::pow(4e-6 / (9e16 * v0), 0.2)).epsilon(1e-4));
    CHECK(off.velocity_after == Approx(v0).epsilon(1e-7));
    // Peak force of the elastic impact: K d_max^(3/2), d_max = (5 m v0^2 / (4 K))^(2/5).
    const double dmax = std::pow(5 * 2e-3 * v0 * v0 / (4 * 3e8), 0.4);
    CHECK(off.peak_force[0] == Approx(3e8 * std::pow(dmax, 1.5)).epsilon(1e-4));
  }
}

TEST_CASE("static indentation under the weight matches Hertz: d = (m g / K)^(2/3)", "[compliant]") {
  // Table limit at rest (Gamma = 0): dropped, it bounces a few times and settles.
  const Plant p = table(0.0, 30e3, 1e-3);
  CompliantOptions o;
  o.stiffness = 1.0337e8;
  const CompliantEngine eng(ContactSystem(p, false, 0.6), o);
  State s;
  s.body.height = 1e-6;
  const SimTime horizon{20'000, 0.0};
  int events = 0;
  while (eng.advance(s, horizon).kind != EventKind::horizon) ++events;
  CHECK(events >= 1);
  CHECK(s.contact[0] == FootContact::stuck);
  const double d = static_indentation(1e-3 * g0, 1.0337e8);
  CHECK(-s.body.height == Approx(d).epsilon(1e-8));
  CHECK(std::fabs(s.body.velocity) < 1e-10);
  CHECK(eng.contact_force(s, 0) == Approx(1e-3 * g0).epsilon(1e-6));

  // The same through simulate(): the table at rest on its Hertz contact is `resting`,
  // in contact all the time, carrying its weight; the run reaches its 1e8-period bound
  // at once because the steady state is skipped.
  Design dz;
  dz.model.kind = ModelKind::table;
  dz.table.gamma = 0;
  dz.table.mass = 2e-3;
  dz.contact.model = ContactModel::compliant;
  dz.init.height = 1e-6;
  SimulateOptions so;
  so.transient = 0;
  so.impacts = 5;
  const SimulationSummary r = simulate(dz, analyze(dz), so);
  CHECK(r.classification.motion == MotionClass::resting);
  CHECK(r.simulated_s == Approx(1e8 / 30e3).epsilon(1e-9));
  CHECK(r.contact_fraction[0] == Approx(1.0).margin(1e-6));
  CHECK(r.contact_force_mean_n[0] == Approx(2e-3 * g0).epsilon(1e-6));
}

TEST_CASE("static indentation of the crawler on its two feet matches Hertz under the body's weight", "[compliant]") {
  // Drive off (0 V): dropped from 0.3 um the crawler bounces, settles and rests on both
  // feet. Heave-only: each foot carries half the weight, d = (m g / (2K))^(2/3). Heave +
  // pitch: the feet share the weight by the lever rule, F_0 = m g r_1 / (r_1 - r_0), and
  // indent by d_i = (F_i / K)^(2/3), which fixes Y and theta (d_i = -(Y + r_i theta)).
  for (bool pitch : {false, true}) {
    const Design d = crawler_at_rest(pitch);
    const BeamResponse beam = analyze(d);
    const Plant& p = beam.plant;
    const CompliantEngine eng(contact_system(d, beam), compliant_options(d));  // the production factory
    State s = initial_state(d, eng.system());
    const SimTime horizon{200'000, 0.0};
    int events = 0;
    while (eng.advance(s, horizon).kind != EventKind::horizon) ++events;
    CHECK(events >= 2);
    REQUIRE(s.contact[0] == FootContact::stuck);
    REQUIRE(s.contact[1] == FootContact::stuck);
    const double W = p.body.mass_kg * p.gravity, K = eng.stiffness();
    const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m;
    REQUIRE(r0 < 0);
    REQUIRE(r1 > 0);
    const double F0 = pitch ? W * r1 / (r1 - r0) : W / 2, F1 = W - F0;
    const double d0 = static_indentation(F0, K), d1 = static_indentation(F1, K);
    const double theta = pitch ? -(d1 - d0) / (r1 - r0) : 0.0, Y = -d0 - r0 * theta;
    CHECK(s.body.height == Approx(Y).epsilon(1e-7));
    CHECK(s.body.pitch == Approx(theta).margin(1e-7 * std::fabs(d0 / r0)));
    CHECK(std::fabs(s.body.velocity) < 1e-9);
    CHECK(eng.contact_force(s, 0) == Approx(F0).epsilon(1e-6));
    CHECK(eng.contact_force(s, 1) == Approx(F1).epsilon(1e-6));
    CHECK(eng.system().gap(s, 0) == Approx(-d0).epsilon(1e-6));
    CHECK(eng.system().gap(s, 1) == Approx(-d1).epsilon(1e-6));
    if (pitch) CHECK(F0 > 1.4 * F1);  // the trailing foot sits nearer the centre of mass
  }
}

TEST_CASE("simulate() on a compliant floor reports the floor: mean indentation and max height at rest", "[compliant]") {
  // Resting on its Hertz contact, the mean indentation over the kept window is the static
  // sink (m g / K)^(2/3), and the body's highest point is that far below its rigid-floor
  // resting height, for K over twelve decades. The table is at rest (Gamma = 0), so its
  // frequency is only the time unit: set near the contact's own, sqrt(1.5 K d0^0.5 / m)
  // over 2 pi, so that every K costs the same few periods. feet.radius = 1 m keeps the
  // softest floor within Hertz's premise (sink < radius).
  for (double K : {1.0, 1e3, 1e6, 1e9, 1e12}) {
    INFO("K = " << K);
    Design d;
    d.model.kind = ModelKind::table;
    d.table.gamma = 0;
    d.table.mass = 1e-3;
    d.contact.model = ContactModel::compliant;
    d.contact.restitution = 0.5;
    d.contact.stiffness = K;
    d.feet.radius = 1;
    const double sink = static_indentation(d.table.mass * g0, K);
    d.table.frequency = std::sqrt(1.5 * K * std::sqrt(sink) / d.table.mass) / (2 * pi);
    d.init.height = 0.1 * sink;
    SimulateOptions so;
    so.transient = 1000;  // more than its bounces: the kept window is its rest (from the last landing)
    so.impacts = 5;
    const SimulationSummary r = simulate(d, analyze(d), so);
    CHECK(r.classification.motion == MotionClass::resting);
    REQUIRE(r.mean_indentation_m.size() == 1);
    CHECK(r.mean_indentation_m[0] == Approx(sink).epsilon(0.01));
    CHECK(r.max_height_m == Approx(-sink).epsilon(0.01));
  }
  // The crawler at 0 V on both feet: each foot's mean indentation is the lever rule's,
  // d_i = (F_i / K)^(2/3) with F_0 = m g r_1 / (r_1 - r_0) (heave-only: half the weight).
  for (bool pitch : {false, true}) {
    const Design d = crawler_at_rest(pitch);
    const BeamResponse beam = analyze(d);
    SimulateOptions so;
    so.transient = 0;
    so.impacts = 5;
    const SimulationSummary r = simulate(d, beam, so);
    CHECK(r.classification.motion == MotionClass::resting);
    const Plant& p = beam.plant;
    const double W = p.body.mass_kg * p.gravity, K = compliant_options(d).stiffness;
    const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m;
    const double F0 = pitch ? W * r1 / (r1 - r0) : W / 2;
    REQUIRE(r.mean_indentation_m.size() == 2);
    CHECK(r.mean_indentation_m[0] == Approx(static_indentation(F0, K)).epsilon(0.01));
    CHECK(r.mean_indentation_m[1] == Approx(static_indentation(W - F0, K)).epsilon(0.01));
  }
}

TEST_CASE("rigid limit on the crawler: one impact's release and rebound converge to Newton's as K^(-2/5)", "[compliant]") {
  // The nominal crawler (Gamma ~ 1e4) in flight, foot 0 closing on the floor at
  // mid-stroke (omega t + psi_0 = 5 pi / 4, foot moving down at 0.71 A_0 omega) with the
  // body at -0.1 m/s; foot 1 is far off. The rigid engine's Newton impact against
  // the compliant contact of growing stiffness: the onset IS the rigid impact (the same
  // closed-form flight), and the release time, the body's velocities after it
  // (gravity's share over the contact removed) and the foot's rebound rate converge to
  // the rigid ones at the rate of the contact time, K^(-2/5).
  for (bool pitch : {false, true}) {
    Design d;
    d.model.pitch = pitch;
    const Plant p = analyze(d).plant;
    const double w = p.omega_rad_s, e = d.contact.restitution;
    State s0;
    s0.time.phase = std::fmod(5 * pi / 4 - p.feet[0].phase_rad + 8 * pi, 2 * pi);
    s0.body.height = 1e-9 - p.feet[0].amplitude_m * std::sin(5 * pi / 4);
    s0.body.velocity = -0.1;
    const RigidEngine rigid(ContactSystem(p, pitch, e));
    REQUIRE(rigid.system().gap(s0, 1) > 1e-6);
    State a = s0;
    const SimTime horizon{1'000'000, 0.0};
    const Event ri = rigid.advance(a, horizon);
    REQUIRE(ri.kind == EventKind::impact);
    REQUIRE(ri.foot == 0);
    REQUIRE(ri.time.seconds_since(s0.time, w) < 0.1 / w);
    {  // isolated: the next rigid event comes far later than the longest contact below
      State a2 = a;
      CHECK(rigid.advance(a2, horizon).time.seconds_since(ri.time, w) * w > 2.0);
    }
    CHECK(ri.velocity_after == Approx(-e * ri.velocity_before).epsilon(1e-12));

    std::vector<double> ks, dt, dv, dw, drate;
    for (double K : {1e15, 1e16, 1e17, 1e18, 1e19}) {
      CompliantOptions o;
      o.stiffness = K;
      const CompliantEngine eng(ContactSystem(p, pitch, e), o);
      State b = s0;
      const Event on = eng.advance(b, horizon);
      REQUIRE(on.kind == EventKind::impact);
      REQUIRE(on.foot == 0);
      CHECK(std::fabs(on.time.seconds_since(ri.time, w)) * w < 1e-9);
      CHECK(on.velocity_before == Approx(ri.velocity_before).epsilon(1e-9));
      const Event off = eng.advance(b, horizon);
      REQUIRE(off.kind == EventKind::liftoff);
      REQUIRE(off.foot == 0);
      const double t = off.time.seconds_since(ri.time, w);
      ks.push_back(K);
      dt.push_back(t * w);  // rad
      dv.push_back((b.body.velocity + p.gravity * t) / a.body.velocity - 1);
      if (pitch) dw.push_back(b.body.pitch_rate / a.body.pitch_rate - 1);
      drate.push_back(off.velocity_after / ri.velocity_after - 1);
    }
    // Measured rates (least squares over the five decades) and the error at K = 1e19.
    CHECK(loglog_slope(ks, dt) == Approx(-0.4).margin(0.02));
    CHECK(loglog_slope(ks, dv) == Approx(-0.4).margin(0.02));
    CHECK(loglog_slope(ks, drate) == Approx(-0.4).margin(0.02));
    if (pitch) CHECK(loglog_slope(ks, dw) == Approx(-0.4).margin(0.02));
    for (size_t i = 0; i < ks.size(); ++i) {
      // First-order terms in the contact time, of fixed sign: the foot's own motion
      // changes during the contact (here it decelerates downward, u_0'' > 0).
      CHECK(dt[i] > 0);
      CHECK(dv[i] < 0);
      CHECK(drate[i] > 0);
      if (i > 0) CHECK(std::fabs(dv[i]) < std::fabs(dv[i - 1]));
    }
    CHECK(dt.back() < 4e-3);  // rad
    CHECK(std::fabs(dv.back()) < 2e-3);
    CHECK(std::fabs(drate.back()) < 2e-3);
    if (pitch) CHECK(std::fabs(dw.back()) < 2e-3);
  }
}

TEST_CASE("rigid limit: the period-1 table orbit converges as K^(-2/5)", "[compliant]") {
  // Closed form (model.md s.4), one impact per period for
  // Gamma_1 = pi (1-e)/(1+e) < Gamma < Gamma_1,PD: the ball leaves at pi g / omega and
  // lands at -pi g / omega, at the phase where the table's rate is
  // (1-e)/(1+e) pi g / omega, i.e. cos(phi) = Gamma_1 / Gamma (the stable root, phi in
  // (0, pi/2), table decelerating upward). Relative rates: -2/(1+e) and 2e/(1+e) pi g / omega.
  const double e = 0.5, gamma = 1.3, hz = 50, m = 1e-3;
  const Plant p = table(gamma, hz, m);
  const double w = p.omega_rad_s, A = p.feet[0].amplitude_m;
  const double g1 = pi * (1 - e) / (1 + e), g1pd = std::sqrt(g1 * g1 + std::pow(2 * (1 + e * e) / ((1 + e) * (1 + e)), 2));
  REQUIRE(gamma > g1);
  REQUIRE(gamma < g1pd);
  const double phi = std::acos(g1 / gamma);
  const double v_in = -2 / (1 + e) * pi * g0 / w, v_out = 2 * e / (1 + e) * pi * g0 / w;

  std::vector<double> ks, onset_err, release_err, vin_err, vout_err;
  for (double K : {1e8, 1e9, 1e10, 1e11, 1e12}) {
    CompliantOptions o;
    o.stiffness = K;
    const CompliantEngine eng(ContactSystem(p, false, e), o);
    // Start on the rigid orbit just after an impact; the compliant orbit attracts it
    // (multipliers of modulus about e).
    State s;
    s.time.phase = phi;
    s.body.height = A * std::sin(phi) + 1e-15;
    s.body.velocity = pi * g0 / w;
    const SimTime horizon{1'000'000, 0.0};
    Event on, off;
    for (int i = 0; i < 160; ++i) {
      const Event ev = eng.advance(s, horizon);
      REQUIRE(ev.kind != EventKind::horizon);
      (ev.kind == EventKind::impact ? on : off) = ev;
    }
    // Still period 1: one onset per period.
    CHECK(off.time.cycle - on.time.cycle <= 1);
    ks.push_back(K);
    onset_err.push_back(on.time.phase - phi);
    release_err.push_back(off.time.phase - phi);
    vin_err.push_back(on.velocity_before / v_in - 1);
    vout_err.push_back(off.velocity_after / v_out - 1);
  }
  // Everything converges to the rigid orbit at the rate of the contact time, K^(-2/5):
  // the onset leads the rigid impact and the release lags it by fixed fractions of the
  // contact time.
  const double s1 = loglog_slope(ks, onset_err), s2 = loglog_slope(ks, release_err);
  const double s3 = loglog_slope(ks, vin_err), s4 = loglog_slope(ks, vout_err);
  CHECK(s1 == Approx(-0.4).margin(0.02));
  CHECK(s2 == Approx(-0.4).margin(0.02));
  CHECK(s3 == Approx(-0.4).margin(0.03));
  CHECK(s4 == Approx(-0.4).margin(0.03));
  CHECK(onset_err.back() < 0);
  CHECK(release_err.back() > 0);
  CHECK(std::fabs(onset_err.back()) < 1e-3);    // rad, at K = 1e12
  CHECK(std::fabs(release_err.back()) < 2e-3);  // rad
  CHECK(std::fabs(vin_err.back()) < 1e-4);
  CHECK(std::fabs(vout_err.back()) < 2e-4);
  for (size_t i = 1; i < ks.size(); ++i) CHECK(std::fabs(onset_err[i]) < std::fabs(onset_err[i - 1]));
}

TEST_CASE("the compliant period-1 table orbit classifies as P = 1 over K = 1", "[compliant]") {
  const double e = 0.5, gamma = 1.3;
  Design d;
  d.model.kind = ModelKind::table;
  d.table.gamma = gamma;
  d.table.frequency = 50;
  d.table.mass = 1e-3;
  d.contact.model = ContactModel::compliant;
  d.contact.restitution = e;
  d.contact.stiffness = 1e9;
  // Released at t = 0 in flight on the rigid orbit.
  const double w = 2 * pi * 50, A = gamma * g0 / (w * w);
  const double phi = std::acos(pi * (1 - e) / (1 + e) / gamma), tau = (2 * pi - phi) / w, vb = pi * g0 / w;
  d.init.height = A * std::sin(phi) + vb * tau - 0.5 * g0 * tau * tau;
  d.init.velocity = vb - g0 * tau;
  SimulateOptions so;
  so.transient = 100;
  so.impacts = 40;
  const SimulationSummary r = simulate(d, analyze(d), so);
  CHECK(r.classification.motion == MotionClass::periodic);
  CHECK(r.classification.period == 1);
  CHECK(r.classification.cycles == 1);
  CHECK(r.classification.points == 2);  // onset (impact) and release (liftoff)
  // Over a periodic orbit the floor carries the weight on average.
  CHECK(r.contact_force_mean_n[0] == Approx(1e-3 * g0).epsilon(1e-3));
  CHECK(r.contact_fraction[0] > 0);
  CHECK(r.contact_fraction[0] < 0.02);
}

TEST_CASE("contact impulses balance the body's momentum, forces never pull", "[compliant]") {
  for (bool pitch : {false, true}) {
    Design d;
    d.contact.model = ContactModel::compliant;
    d.model.pitch = pitch;
    d.contact.restitution = 0.3;
    const BeamResponse beam = analyze(d);
    const Plant& p = beam.plant;
    const CompliantEngine eng(contact_system(d, beam), compliant_options(d));  // the production factory
    State s = initial_state(d, eng.system());
    const State s0 = s;
    const SimTime horizon{4000, 0.0};
    double J[2] = {0, 0};
    int onsets = 0;
    for (;;) {
      const Event ev = eng.advance(s, horizon);
      for (int i = 0; i < 2; ++i) {
        CHECK(ev.impulse[i] >= 0);
        CHECK(ev.peak_force[i] >= 0);
        J[i] += ev.impulse[i];
        CHECK(eng.contact_force(ev.state, i) >= 0);
      }
      if (ev.kind == EventKind::impact) {
        ++onsets;
        CHECK(ev.velocity_before <= 0);
      }
      if (ev.kind == EventKind::liftoff) CHECK(ev.velocity_after >= 0);
      if (ev.kind == EventKind::horizon) break;
    }
    CHECK(onsets > 50);
    const double T = s.time.seconds_since(s0.time, p.omega_rad_s), m = p.body.mass_kg;
    // Heave: sum of impulses = m (V1 - V0) + m g T.
    CHECK(J[0] + J[1] == Approx(m * (s.body.velocity - s0.body.velocity) + m * p.gravity * T).epsilon(1e-7));
    if (pitch) {  // pitch: sum of r_i J_i = I (theta'1 - theta'0)
      const double r0 = p.feet[0].lever_m, r1 = p.feet[1].lever_m;
      CHECK(r0 * J[0] + r1 * J[1] ==
            Approx(p.body.pitch_inertia_kgm2 * (s.body.pitch_rate - s0.body.pitch_rate)).margin(1e-7 * std::fabs(r0 * J[0])));
      CHECK(s.body.pitch != 0.0);
    }
  }
}

TEST_CASE("simulate() dispatches to the compliant engine and reports contact forces", "[compliant]") {
  Design d;
  d.contact.model = ContactModel::compliant;
  d.floor.material = "plexiglas";
  SimulateOptions so;
  so.transient = 100;
  so.impacts = 100;
  std::vector<Event> tape;
  const SimulationSummary r = simulate(d, analyze(d), so, [&tape](const Event& ev) { tape.push_back(ev); });
  REQUIRE(r.contact_fraction.size() == 2);
  REQUIRE(r.contact_force_mean_n.size() == 2);
  REQUIRE(r.contact_force_peak_n.size() == 2);
  CHECK(r.impacts >= 200);
  for (int i = 0; i < 2; ++i) {
    CHECK(r.contact_fraction[i] > 0);
    CHECK(r.contact_fraction[i] < 1);
    CHECK(r.contact_force_peak_n[i] > r.contact_force_mean_n[i]);
  }
  // The floor carries the weight on average, to the momentum change over the window
  // (kept_window.hpp): the engine's impulses are its integrated forces, so to rounding.
  const Plant plant = analyze(d).plant;
  const double weight = plant.body.mass_kg * g0;
  const test::Window w = test::kept_window(tape, initial_state(d, contact_system(d, analyze(d))), r, so.transient,
                                           plant.omega_rad_s);
  const double theorem = test::momentum_mean_force(w, plant.body.mass_kg, plant.gravity);
  INFO("sum F / m g - 1 = " << (r.contact_force_mean_n[0] + r.contact_force_mean_n[1]) / weight - 1
                            << ", the theorem's: " << theorem / weight - 1 << ", residual / m g = "
                            << (r.contact_force_mean_n[0] + r.contact_force_mean_n[1] - theorem) / weight);
  CHECK(std::fabs(r.contact_force_mean_n[0] + r.contact_force_mean_n[1] - theorem) < 1e-12 * weight);

  // Feet too small to lift the body (1 V: amplitudes well below the static
  // indentation): both feet in contact for good, a steady vibration without events.
  Design q = d;
  q.drive.voltage = 1.0;
  q.init.height = 0.2e-6;
  SimulateOptions sq;
  sq.transient = 0;
  sq.impacts = 10;
  std::vector<Event> tq;
  const SimulationSummary rq = simulate(q, analyze(q), sq, [&tq](const Event& ev) { tq.push_back(ev); });
  const State q0 = initial_state(q, contact_system(q, analyze(q)));
  // Driven, it is not at rest: it rides its contacts with the feet.
  CHECK(rq.classification.motion == MotionClass::permanent_contact);
  CHECK(rq.contact_fraction[0] == Approx(1.0).margin(1e-6));
  CHECK(rq.contact_fraction[1] == Approx(1.0).margin(1e-6));
  const double bq = test::momentum_mean_force(test::kept_window(tq, q0, rq, sq.transient, plant.omega_rad_s),
                                              plant.body.mass_kg, plant.gravity);
  // Its window is mostly steady periods the engine skipped, their forces those of periods
  // that repeat to steady_tolerance: the theorem holds to that.
  const double steady = CompliantOptions{}.steady_tolerance;
  CHECK(std::fabs(rq.contact_force_mean_n[0] + rq.contact_force_mean_n[1] - bq) < steady * weight);
  CHECK(rq.contact_force_peak_n[0] > rq.contact_force_mean_n[0]);
  // Settling into contact within the transient, the window starts at the first
  // checkpoint (a checkpoint interval without an event): the same contact fractions and forces.
  sq.transient = 1000;
  std::vector<Event> tt;
  const SimulationSummary rt = simulate(q, analyze(q), sq, [&tt](const Event& ev) { tt.push_back(ev); });
  CHECK(rt.classification.motion == MotionClass::permanent_contact);
  CHECK(rt.window.transient_rule == WindowRule::contact);
  CHECK(rt.contact_fraction[0] == Approx(1.0).margin(1e-6));
  CHECK(rt.contact_fraction[1] == Approx(1.0).margin(1e-6));
  const double bt = test::momentum_mean_force(test::kept_window(tt, q0, rt, sq.transient, plant.omega_rad_s),
                                              plant.body.mass_kg, plant.gravity);
  CHECK(std::fabs(rt.contact_force_mean_n[0] + rt.contact_force_mean_n[1] - bt) < steady * weight);
}

TEST_CASE("the compliant bench counts whole runs of drive periods on the nominal crawler", "[compliant]") {
  // What `gallop bench` reports as compliant_periods_per_second; the rate itself is a
  // benchmark, its counts are checked here: every run is the same 300 periods from the
  // release, with the contact onsets run() counts on the same engine (steady skip off).
  Design d;
  d.floor.material = "delrin";
  const CompliantRate r = measure_compliant_rate(d, 0.02, 300);
  CHECK(r.runs >= 1);
  CHECK(r.periods == Approx(300.0 * r.runs).epsilon(1e-9));
  CHECK(r.seconds >= 0.02);
  Design q = d;
  q.contact.model = ContactModel::compliant;
  CompliantOptions co = compliant_options(q);
  co.steady_skip = false;
  const CompliantEngine engine(contact_system(q, analyze(q)), co);
  State s = initial_state(q, engine.system());
  RunLimits limits;
  limits.max_events = 1'000'000;
  limits.max_periods = 300;
  const RunResult one = run(engine, s, limits, [](const Event&) { return true; });
  REQUIRE(one.end == RunEnd::horizon);
  CHECK(one.impacts > 10);  // released from 13.75 um at Gamma ~ 1e4 it bounces
  CHECK(r.onsets == r.runs * one.impacts);
}

TEST_CASE("a graze of one foot while the other indents a soft floor is found between samples", "[compliant]") {
  // Heave + pitch, no gravity. Foot 0 sits under the centre of mass (lever 0: its force
  // does not pitch the body) and does not move; the body falls on it at v0 and makes one
  // elastic Hertz contact, indenting it by d(t) up to d_max = (5/4)^(2/5) d* at
  // t_p = t_on + t_c / 2. Foot 1 (lever 1 cm, the pitch constant while it is free)
  // vibrates with A_1 = 0.3 d*, phased to stand highest at t_p, and the pitch holds it
  // c = d_max - A_1 - delta above foot 0. Its gap during foot 0's contact is
  //     g_1(t) = -delta + (d_max - d(t)) - A_1 (1 - cos omega (t - t_p)),
  // lowest at t_p: it dips delta = 1e-9 d* below the floor for
  // 2 sqrt(2 delta / (K d_max^1.5 / m - A_1 omega^2)) = 8e-5 t*, so foot 1 must touch.
  // With one dense-output sample per step (steps of 0.028 t*, set by the tolerances) the
  // samples straddle the dip, and their Hermite interpolant overshoots g_1 there by up to
  // d'''' w^4 / 384 = 3e-9 d* (d'''' = (3/2) (K/m)^2 d_max^2: foot 0's force's second
  // derivative), while the feet-only bound on g_1'''', 2 A_1, allows 1e-11 d* (and the
  // slack for the integration error 3e-11 d*): a search with only that bound clears the
  // interval and misses the contact.
  constexpr double m = 1e-3, K = 1e6, v0 = 1e-3, r1 = 0.01;  // kg, N/m^1.5 (a soft floor), m/s, m
  const double w = 2 * pi * 50;
  const double ds = impact_length(m, K, v0), ts = impact_time(m, K, v0);
  const double dmax = std::pow(1.25, 0.4) * ds, tc = hertz_elastic_time_factor * ts;
  const double delta = 1e-9 * ds, h0 = 1e-3 * ds, tp = h0 / v0 + tc / 2;
  Plant p;
  p.omega_rad_s = w;
  p.gravity = 0;
  p.body.mass_kg = m;
  p.body.pitch_inertia_kgm2 = 1e-4 * m;
  FootMotion f0, f1;
  f1.lever_m = r1;
  f1.amplitude_m = 0.3 * ds;
  f1.phase_rad = std::fmod(pi / 2 - w * tp + 100 * pi, 2 * pi);
  p.feet = {f0, f1};
  State s0;
  s0.body.height = h0;
  s0.body.velocity = -v0;
  s0.body.pitch = (dmax - f1.amplitude_m - delta) / r1;
  // Half-width of the dip, closed form.
  const double a1 = f1.amplitude_m * w * w, a0 = K * std::pow(dmax, 1.5) / m;
  const double half = std::sqrt(2 * delta / (a0 - a1));
  REQUIRE(a1 < 0.05 * a0);  // g_1 is lowest at t_p
  REQUIRE(half < 1e-4 * ts);

  struct Seen {
    EventKind kind;
    int foot;
    double t;  // s since the start
  };
  auto run = [&](int samples, double contact_steps, double max_step_periods) {
    CompliantOptions o;
    o.stiffness = K;
    o.chi = 0;  // elastic: d_max and t_c in closed form
    o.samples_per_step = samples;
    o.contact_steps = contact_steps;
    o.max_step_periods = max_step_periods;
    const CompliantEngine eng(ContactSystem(p, true, 0.5), o);
    State s = s0;
    std::vector<Seen> seen;
    for (int n = 0; n < 10; ++n) {
      const Event ev = eng.advance(s, SimTime{100, 0.0});
      if (ev.kind == EventKind::horizon) break;
      seen.push_back({ev.kind, ev.foot, ev.time.seconds_since(s0.time, w)});
    }
    return seen;
  };
  // The reference resolves the contact finely (4096 samples per contact time).
  const std::vector<Seen> ref = run(64, 64, 1.0 / 16);
  const std::vector<Seen> loose = run(1, 1, 1.0);
  for (const std::vector<Seen>* seen : {&ref, &loose}) {
    REQUIRE(seen->size() == 4);
    const std::vector<Seen>& e = *seen;
    CHECK(e[0].kind == EventKind::impact);
    CHECK(e[0].foot == 0);
    CHECK(e[1].kind == EventKind::impact);  // the graze: onset of foot 1...
    CHECK(e[1].foot == 1);
    CHECK(e[2].kind == EventKind::liftoff);  // ...and its release, within one step
    CHECK(e[2].foot == 1);
    CHECK(e[3].kind == EventKind::liftoff);
    CHECK(e[3].foot == 0);
    CHECK(e[0].t == Approx(h0 / v0).epsilon(1e-9));
    CHECK(e[3].t - e[0].t == Approx(tc).epsilon(1e-6));
    // Centred on t_p, and as wide as the closed form (to the integration error in delta).
    CHECK(std::fabs(0.5 * (e[1].t + e[2].t) - tp) < 1e-3 * half);
    CHECK(0.5 * (e[2].t - e[1].t) == Approx(half).epsilon(0.15));
  }
  for (int j = 0; j < 4; ++j) CHECK(std::fabs(loose[j].t - ref[j].t) < 1e-2 * half);
}

TEST_CASE("compliant engine refuses options that break its preconditions", "[compliant]") {
  const Plant p = still_foot(1e-3);
  CompliantOptions o;
  o.stiffness = 1e9;
  CHECK_NOTHROW(CompliantEngine(ContactSystem(p, false, 0.5), o));
  CHECK_THROWS_AS(CompliantEngine(ContactSystem(p, false, 0.0), o), std::invalid_argument);  // chi would be infinite
  o.chi = 1.0;
  CHECK_NOTHROW(CompliantEngine(ContactSystem(p, false, 0.0), o));  // unless chi is given
  o.stiffness = -1;
  CHECK_THROWS_AS(CompliantEngine(ContactSystem(p, false, 0.5), o), std::invalid_argument);
  o.stiffness = 1e9;
  o.samples_per_step = 0;
  CHECK_THROWS_AS(CompliantEngine(ContactSystem(p, false, 0.5), o), std::invalid_argument);
}

// A floor so soft (K = 1e-6) that the body sinks for ever without an event or a steady
// state: past its step budget the engine ends the run as step_limit (no exception), so
// simulate reports the run unsettled with that run_end instead of failing.
TEST_CASE("compliant engine: a run that exhausts the step budget ends step_limit, not with an error", "[compliant]") {
  for (const char* model : {"crawler", "table"}) {
    INFO(model);
    Design design;
    set_key(design, "model.kind", model);
    set_key(design, "contact.model", "compliant");
    if (std::string(model) == "crawler") set_key(design, "contact.stiffness", "1e-6");
    else set_key(design, "table.mass", "1e6");
    validate(design);
    const BeamResponse beam = analyze(design);
    CompliantOptions opts = compliant_options(design);
    opts.max_steps = 2000;
    const ContactSystem system = contact_system(design, beam);
    const CompliantEngine engine(system, opts);
    State state = initial_state(design, system);
    RunLimits limits;
    limits.max_events = 1000;
    RunResult rr;
    REQUIRE_NOTHROW(rr = run(engine, state, limits, [](const Event&) { return true; }));
    CHECK(rr.end == RunEnd::step_limit);
    CHECK(std::string(to_string(rr.end)) == "step_limit");
    CHECK(std::isfinite(state.body.height));
  }
}

TEST_CASE("compliant friction: two equal feet whose tips move oppositely slide opposite ways, the body stays",
          "[compliant][friction]") {
  // Heave-only, no vertical drive, the body resting on its static sink, the tips moving
  // h_0 = a cos(omega t), h_1 = -a cos(omega t): at t = 0 both slips are zero. Neither foot
  // can grip (its cone would have to hold the other's sliding friction mu N as well as
  // m a omega^2 > 0), so the Coulomb law slides them opposite ways; the friction forces
  // cancel exactly and the body does not surge, while the slips follow the tips' rates
  // through every reversal (both at once, each half period).
  Plant p;
  p.omega_rad_s = 2 * pi * 50;
  p.gravity = g0;
  p.body.mass_kg = 1e-3;
  const double a = 1e-6;  // m a omega^2 = 1e-4 N, well inside mu N = 2.5e-3 N
  for (const double phase : {pi / 2, -pi / 2}) {
    FootMotion f;
    f.tangential_amplitude_m = a;
    f.tangential_phase_rad = phase;
    p.feet.push_back(f);
  }
  CompliantOptions o;
  o.stiffness = 1e9;
  const CompliantEngine eng(ContactSystem(p, false, 0.6, 0.5), o);
  State s;
  s.body.height = -static_indentation(0.5 * 1e-3 * g0, o.stiffness);
  for (int i = 0; i < 2; ++i) {
    s.contact[i] = FootContact::stuck;
    s.approach_speed[i] = 1e-6;
  }
  const double rate = a * p.omega_rad_s;
  for (const double phase : {1.0, 4.0, 2 * pi - 1.0}) {  // sin(omega t) > 0, < 0, < 0
    const SimTime horizon{3, phase};
    while (eng.advance(s, horizon).kind != EventKind::horizon) {}
    const std::int8_t forward = std::sin(phase) > 0 ? 1 : -1;  // the sign of h_1' = a omega sin
    CHECK(s.slip[0] == -forward);
    CHECK(s.slip[1] == forward);
    CHECK(std::fabs(s.body.surge_velocity) < 1e-9 * rate);
    CHECK(std::fabs(s.body.surge) < 1e-9 * a);
    CHECK(s.contact[0] == FootContact::stuck);
    CHECK(s.contact[1] == FootContact::stuck);
  }
}
