#include "gallop/analysis/continuation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "gallop/design/errors.hpp"
#include "continuation_core.hpp"

namespace gallop {

const char* to_string(SpecialPoint s) {
  switch (s) {
    case SpecialPoint::none: return "";
    case SpecialPoint::fold: return "fold";
    case SpecialPoint::flip: return "flip";
    case SpecialPoint::neimark_sacker: return "neimark_sacker";
    case SpecialPoint::grazing: return "grazing";
    case SpecialPoint::sticking: return "sticking";
  }
  return "?";
}

namespace {

using namespace continuation_detail;

enum Test { fold_test = 0, flip_test = 1, ns_test = 2, tests = 3 };

struct TestValues {
  std::array<double, tests> v{};
};

TestValues test_values(const TangentMatrix& scaled_df) {
  TestValues t;
  const int d = static_cast<int>(scaled_df.rows());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
  t.v[fold_test] = (Eigen::MatrixXd(scaled_df) - I).determinant();
  t.v[flip_test] = (Eigen::MatrixXd(scaled_df) + I).determinant();
  if (d >= 4) {
    const auto mu = multipliers_of(scaled_df);
    std::complex<double> p = 1;
    for (std::size_t i = 0; i < mu.size(); ++i)
      for (std::size_t j = i + 1; j < mu.size(); ++j) p *= mu[i] * mu[j] - 1.0;
    t.v[ns_test] = p.real();
  } else {
    t.v[ns_test] = 1;
  }
  return t;
}

// A complex pair on the unit circle (not a real pair with product 1).
bool has_unit_complex_pair(const std::vector<std::complex<double>>& mu) {
  for (const auto& m : mu)
    if (std::fabs(m.imag()) > 1e-6 && std::fabs(std::abs(m) - 1) < 1e-4) return true;
  return false;
}

// The scaled arclength to which a change of the sequence of events is located.
constexpr double boundary_step = 1e-6;

template <class Engine>
class Tracer {
 public:
  Tracer(const ContinuationOptions& o, ContinuationResult& out) : o_(o), out_(out) {}

  // Continue the branch of `sys` from its converged sample s0 in the direction of
  // `direction` (a scaled unknown vector the first tangent must not oppose).
  void run(const OrbitSystem<Engine>& sys, Sample s0, const Eigen::VectorXd& direction, int parent, int depth,
           int parent_flip) {
    const int id = open_branch(sys, parent, parent_flip);
    const Corrector<OrbitSystem<Engine>> corr(sys, o_.corrector_iterations);
    Walk w(sys, corr, id, std::move(s0));
    w.t = tangent(w.s0, direction);
    if (!w.t) w.end = "failure: no tangent at the start";
    push(sys, w.s0, id, w.arclength, SpecialPoint::none);
    w.psi = test_values(sys.scaled_df(w.s0));
    w.ds = o_.step;
    while (w.end.empty()) {
      if (static_cast<std::int64_t>(out_.points.size() - out_.branches[id].first) >= o_.max_steps) {
        w.end = "max_steps";
        break;
      }
      ArclengthStep st = arclength_step(corr, w.s0, *w.t, w.ds);
      if (!st.accepted()) {
        on_rejected(w, st.a);
        continue;
      }
      const double lam = sys.lambda_of(st.a.s.x);
      if (lam < lo() || lam > hi()) {
        end_on_bound(w, st.a);
        break;
      }
      move_to(w, std::move(st.a.s), w.ds, *st.next_tangent);
      if (st.a.iterations <= 3) w.ds = std::min(1.5 * w.ds, o_.max_step);
    }
    out_.branches[id].count = out_.points.size() - out_.branches[id].first;
    out_.branches[id].end = w.end;
    if (depth > 0)
      for (std::size_t f : w.flips) switch_at(sys, f, id, depth);
    if (w.next) run(w.next->sys, std::move(w.next->s), w.next->t, id, depth, -1);
  }

 private:
  double lo() const { return std::min(o_.from, o_.to); }
  double hi() const { return std::max(o_.from, o_.to); }
  double lambda_tolerance(double lambda) const {
    return o_.locate_tolerance * std::max(std::fabs(lambda), 1e-6 * std::fabs(o_.to - o_.from));
  }

  struct Boundary {
    bool found = false;
    bool sticks = false;
    double sigma = 0, sigma_bad = 0;
    Sample s;
  };
  struct Next {
    OrbitSystem<Engine> sys;
    Sample s;
    Eigen::VectorXd t;
  };
  // One branch's walk: its last point and what the walk has found so far.
  struct Walk {
    Walk(const OrbitSystem<Engine>& system, const Corrector<OrbitSystem<Engine>>& corrector, int branch, Sample start)
        : sys(system), corr(corrector), id(branch), s0(std::move(start)) {}
    const OrbitSystem<Engine>& sys;
    const Corrector<OrbitSystem<Engine>>& corr;
    int id;
    Sample s0;                         // the last point
    std::optional<Eigen::VectorXd> t;  // its unit tangent
    TestValues psi{};                  // its test values
    double ds = 0;                     // the next step, scaled arclength
    double arclength = 0;              // of s0 along the branch
    std::vector<std::size_t> flips;    // the branch's flips (indices into bifurcations)
    std::string end;                   // why the branch ended; empty while it goes on
    std::optional<Next> next;          // the same orbit with another resolved chatter count
  };

  int open_branch(const OrbitSystem<Engine>& sys, int parent, int parent_flip) {
    const int id = static_cast<int>(out_.branches.size());
    Branch br;
    br.parent = parent;
    br.impacts = sys.impacts();
    br.cycles = sys.cycles();
    br.first = out_.points.size();
    out_.branches.push_back(br);
    if (parent_flip >= 0) out_.bifurcations[static_cast<std::size_t>(parent_flip)].switched_to = id;
    return id;
  }

  // The point s, sigma along the tangent from the walk's last point: the special points
  // between them located, then s pushed as `kind`.
  void record(Walk& w, const Sample& s, double sigma, SpecialPoint kind) {
    locate_between(w.sys, w.corr, w.s0, *w.t, w.psi, s, sigma, w.id, w.arclength, w.flips);
    w.arclength += sigma;
    push(w.sys, s, w.id, w.arclength, kind);
  }
  // ... and the walk goes on from s, along tangent tn.
  void move_to(Walk& w, Sample s, double sigma, const Eigen::VectorXd& tn) {
    record(w, s, sigma, SpecialPoint::none);
    w.psi = test_values(w.sys.scaled_df(s));
    w.s0 = std::move(s);
    w.t = tn;
  }

  // A step not accepted: a smaller step, or the point where the sequence of events
  // changes, where the branch ends (grazing, sticking), goes on past it (the failure was
  // Newton's), or goes on with another resolved chatter count.
  void on_rejected(Walk& w, const Attempt& a) {
    // A changed sequence of events, or a map whose end impact is not the continuation of
    // the orbit's (the phase residual jumps: an earlier impact joined, a grazing), at the
    // predictor or at the corrected point, or a map that failed on the way (another foot
    // struck first).
    const Sample& s0 = w.s0;
    const bool sequence_changed =
        (a.ok && (a.s.map.itinerary != s0.map.itinerary || a.s.map.sticks != s0.map.sticks)) ||
        a.first_changed(s0) || std::fabs(a.first_phase_residual) > 1.0 || (!a.ok && !a.s.map.ok);
    if (!sequence_changed && w.ds > o_.min_step) {
      w.ds = std::max(0.5 * w.ds, 0.5 * o_.min_step);
      return;
    }
    if (!sequence_changed) {
      w.end = "failure: no corrector converges (" + a.failure + ")";
      return;
    }
    // A long step can cut across a fold or a bend of the branch (the tangent's plane meets
    // it beyond, or not near the predictor), where the orbit on the way keeps its sequence:
    // the change is believed, and bisected, only over a step of the bisection's resolution.
    if (w.ds > boundary_step) {
      w.ds = std::max(0.5 * w.ds, boundary_step);
      return;
    }
    Boundary b = boundary(w.corr, s0, *w.t, w.ds);
    if (b.found && past_boundary(w, b)) return;
    if (b.found && w.s0.map.sticks && !b.sticks && reseats_ < 64 && reseat(w, b)) return;
    const SpecialPoint kind = b.sticks ? SpecialPoint::sticking : SpecialPoint::grazing;
    if (b.found)
      record(w, b.s, b.sigma, kind);
    else
      out_.points.back().special = kind;
    bifurcation(kind, w.id);
    w.end = to_string(kind);
  }

  // The corrector a little past the boundary point b along its tangent tb (4 brackets of
  // the bisection, at least min_step): where the branch would go on.
  struct Probe {
    double sigma;
    Eigen::VectorXd x;  // the predictor
    Attempt a;
  };
  Probe probe_past(const Corrector<OrbitSystem<Engine>>& corr, const Boundary& b, const Eigen::VectorXd& tb) const {
    const double sigma = std::max(4 * (b.sigma_bad - b.sigma), o_.min_step);
    Eigen::VectorXd x = b.s.x + sigma * tb;
    Attempt a = corr.solve(x, tb, tb.dot(b.s.x) + sigma);
    return Probe{sigma, std::move(x), std::move(a)};
  }

  // The branch goes on from the boundary point b when a probe a little past it converges
  // on the same sequence of events: then the walk moves to b, with a smaller step.
  bool past_boundary(Walk& w, Boundary& b) {
    const auto tb = tangent(b.s, *w.t);
    if (!tb) return false;
    const Probe p = probe_past(w.corr, b, *tb);
    if (!keeps_sequence(p.a, w.s0, p.x, p.sigma) || std::fabs(p.a.first_phase_residual) > 1.0) return false;
    move_to(w, std::move(b.s), b.sigma, *tb);
    w.ds = std::max(0.25 * w.ds, o_.min_step);
    return true;
  }

  // An orbit that sticks on both sides, whose map now ends one impact early or late: the
  // engine resolved one chatter impact more or fewer before summing the tail (the count
  // moves with the parameter), not a grazing. The same orbit goes on with P +/- 1
  // impacts, on a branch of its own (w.next); no special point.
  bool reseat(Walk& w, const Boundary& b) {
    const auto tb = tangent(b.s, *w.t);
    for (int dp : {+1, -1}) {
      if (!tb || w.sys.impacts() + dp < 1) continue;
      OrbitSystem<Engine> other = w.sys.with_impacts(w.sys.impacts() + dp);
      const Corrector<OrbitSystem<Engine>> c2(other, o_.corrector_iterations);
      Probe p = probe_past(c2, b, *tb);
      if (!(p.a.ok && p.a.s.map.sticks && (p.a.s.x - p.x).norm() <= p.sigma)) continue;
      const double lam = w.sys.lambda_of(p.a.s.x);
      if (lam < lo() || lam > hi()) continue;  // past the interval: the branch ends there
      record(w, b.s, b.sigma, SpecialPoint::none);
      ++reseats_;
      w.end = "chatter count: " + std::to_string(w.sys.impacts()) + " -> " + std::to_string(other.impacts()) +
              " impacts";
      w.next.emplace(Next{std::move(other), std::move(p.a.s), *tb});
      return true;
    }
    return false;
  }

  // The accepted point a lies beyond the interval: the end point on the bound it crossed.
  void end_on_bound(Walk& w, const Attempt& a) {
    const OrbitSystem<Engine>& sys = w.sys;
    const Eigen::VectorXd& x = w.s0.x;
    const double lam = sys.lambda_of(a.s.x);
    const double bound = lam < lo() ? lo() : hi();
    Eigen::VectorXd e = Eigen::VectorXd::Zero(sys.n());
    e(sys.n() - 1) = 1;
    const double l0 = sys.lambda_of(x);
    const double frac = std::clamp((bound - l0) / (lam - l0), 0.0, 1.0);
    const Attempt ab = w.corr.solve(x + frac * (a.s.x - x), e, bound / sys.lambda_scale());
    if (ab.ok && ab.s.map.itinerary == w.s0.map.itinerary) record(w, ab.s, w.t->dot(ab.s.x - x), SpecialPoint::none);
    w.end = "interval";
  }

  void push(const OrbitSystem<Engine>& sys, const Sample& s, int id, double arclength, SpecialPoint special) {
    BranchPoint p;
    p.branch = id;
    p.value = sys.lambda_of(s.x);
    p.arclength = arclength;
    p.z = s.map.z;  // F^P(z) = z at the solution; its phase is in [0, 2 pi)
    p.z.phase = s.map.start.phase;
    const SectionState z = sys.z_of(s.x);
    p.z.velocity = z.velocity;
    p.z.pitch = z.pitch;
    p.z.pitch_rate = z.pitch_rate;
    p.foot = sys.foot();
    p.impacts = sys.impacts();
    p.cycles = sys.cycles();
    p.jacobian = s.map.jacobian;
    p.multipliers = multipliers_of(s.map.jacobian);
    p.stable = !p.multipliers.empty() && std::abs(p.multipliers.front()) < 1;
    p.sticks = s.map.sticks;
    p.special = special;
    try {
      p.orbit = sys.impacts_at(z, p.value);
    } catch (const InputError&) {
      p.orbit.clear();
    }
    out_.points.push_back(std::move(p));
    if (o_.on_point) o_.on_point(out_.points.size(), out_.branches.size());
    if (special != SpecialPoint::none && special != SpecialPoint::grazing && special != SpecialPoint::sticking)
      bifurcation(special, id);
  }

  void bifurcation(SpecialPoint kind, int id) {
    Bifurcation b;
    b.type = kind;
    b.branch = id;
    b.point = out_.points.size() - 1;
    b.value = out_.points.back().value;
    b.impacts = out_.points.back().impacts;
    b.cycles = out_.points.back().cycles;
    out_.bifurcations.push_back(b);
  }

  // Special points between the point s0 (test values psi) and s1, a scaled arclength
  // sigma1 along t from s0: each sign change located and pushed, in arclength order.
  void locate_between(const OrbitSystem<Engine>& sys, const Corrector<OrbitSystem<Engine>>& corr, const Sample& s0,
                      const Eigen::VectorXd& t, const TestValues& psi, const Sample& s1, double sigma1, int id,
                      double arclength, std::vector<std::size_t>& flips) {
    const TestValues psi1 = test_values(sys.scaled_df(s1));
    struct Found {
      double sigma;
      Sample s;
      SpecialPoint kind;
    };
    std::vector<Found> found;
    for (int k = 0; k < tests; ++k) {
      const double fa = psi.v[k], fb = psi1.v[k];
      if (!(fa * fb < 0)) continue;
      auto f = [&](const Sample& s) { return test_values(sys.scaled_df(s)).v[k]; };
      auto r = locate_root(corr, s0, t, fa, s1, sigma1, fb, f);
      if (!r) continue;
      const SpecialPoint kind = k == fold_test ? SpecialPoint::fold
                                : k == flip_test ? SpecialPoint::flip
                                                 : SpecialPoint::neimark_sacker;
      if (kind == SpecialPoint::neimark_sacker && !has_unit_complex_pair(multipliers_of(r->s.map.jacobian))) continue;
      found.push_back({r->sigma, std::move(r->s), kind});
    }
    std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.sigma < b.sigma; });
    for (Found& f : found) {
      push(sys, f.s, id, arclength + f.sigma, f.kind);
      if (f.kind == SpecialPoint::flip) flips.push_back(out_.bifurcations.size() - 1);
    }
  }

  struct Root {
    double sigma;
    Sample s;
  };
  // Illinois regula falsi on the arclength sigma in (0, sigma1) for f(sample) = 0, a
  // corrector at every trial; until lambda is known to lambda_tolerance (and, where the
  // branch turns in lambda, a fold, the bracket is below 1e-7 in scaled arclength).
  template <class F>
  std::optional<Root> locate_root(const Corrector<OrbitSystem<Engine>>& corr, const Sample& s0,
                                  const Eigen::VectorXd& t, double fa, const Sample& s1, double sigma1, double fb,
                                  const F& f) const {
    const auto& sys = corr.system();
    double a = 0, b = sigma1;
    Sample sa = s0, sb = s1;
    int side = 0;
    for (int it = 0; it < 100; ++it) {
      const double la = sys.lambda_of(sa.x), lb = sys.lambda_of(sb.x);
      if ((std::fabs(la - lb) <= lambda_tolerance(0.5 * (la + lb)) && b - a <= 1e-7) || b - a <= 1e-14) break;
      double c = (a * fb - b * fa) / (fb - fa);
      if (!(c > a && c < b)) c = 0.5 * (a + b);
      Attempt at = corr.solve(s0.x + c * t, t, t.dot(s0.x) + c);
      if (!at.ok) {
        c = 0.5 * (a + b);
        at = corr.solve(s0.x + c * t, t, t.dot(s0.x) + c);
        if (!at.ok) break;
      }
      const double fc = f(at.s);
      if (fc == 0) return Root{c, std::move(at.s)};
      if ((fc < 0) == (fa < 0)) {
        a = c;
        fa = fc;
        sa = std::move(at.s);
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = c;
        fb = fc;
        sb = std::move(at.s);
        if (side == +1) fa *= 0.5;
        side = +1;
      }
    }
    // The end nearer the root by the last secant.
    const double ca = std::fabs(fa), cb = std::fabs(fb);
    if (ca <= cb) return Root{a, std::move(sa)};
    return Root{b, std::move(sb)};
  }

  // Bisect (0, sigma_bad) for the last arclength whose corrected orbit keeps s0's itinerary.
  Boundary boundary(const Corrector<OrbitSystem<Engine>>& corr, const Sample& s0, const Eigen::VectorXd& t,
                    double sigma_bad) const {
    const auto& sys = corr.system();
    Boundary out;
    double a = 0, b = sigma_bad;
    Sample sa = s0;
    bool have = false;
    for (int it = 0; it < 200; ++it) {
      const double la = sys.lambda_of(sa.x), lb = sys.lambda_of(s0.x + b * t);
      if ((std::fabs(la - lb) <= lambda_tolerance(la) && b - a <= boundary_step) || b - a <= 1e-15) break;
      const double c = 0.5 * (a + b);
      Attempt at = corr.solve(s0.x + c * t, t, t.dot(s0.x) + c);
      if (keeps_sequence(at, s0, s0.x + c * t, c)) {
        a = c;
        sa = std::move(at.s);
        have = true;
      } else {
        b = c;
      }
    }
    // What lies beyond: the map just past the boundary sticks where the orbit did not (or
    // the reverse), or not (a grazing impact joined the sequence).
    const Sample beyond = sys.sample(s0.x + b * t, false);
    out.sticks = beyond.map.sticks != s0.map.sticks || beyond.map.failure.find("stuck") != std::string::npos;
    out.found = have;
    out.sigma = a;
    out.sigma_bad = b;
    out.s = std::move(sa);
    return out;
  }

  // The doubled branch at flip `f` of the branch just run on `sys`.
  void switch_at(const OrbitSystem<Engine>& sys, std::size_t f, int id, int depth) {
    const Bifurcation bif = out_.bifurcations[f];
    const BranchPoint& p = out_.points[bif.point];
    // The flip point again (sample with derivatives), and its tangent on the P branch.
    Eigen::VectorXd e = Eigen::VectorXd::Zero(sys.n());
    e(sys.n() - 1) = 1;
    const Corrector<OrbitSystem<Engine>> corr(sys, o_.corrector_iterations);
    Attempt af = corr.solve(sys.x_of(p.z, p.value), e, p.value / sys.lambda_scale());
    if (!af.ok) return;
    const auto t1 = tangent(af.s, e);
    if (!t1) return;
    // The -1 eigenvector of DF, scaled.
    Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(sys.scaled_df(af.s)));
    int k = 0;
    for (int i = 1; i < es.eigenvalues().size(); ++i)
      if (std::abs(es.eigenvalues()(i) + 1.0) < std::abs(es.eigenvalues()(k) + 1.0)) k = i;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(sys.n());
    v.head(sys.dim()) = es.eigenvectors().col(k).real();
    // Within the 2-D kernel of the doubled system at the flip: orthogonal to the P branch.
    Eigen::VectorXd t2 = v - v.dot(*t1) * *t1;
    if (!(t2.norm() > 1e-12)) return;
    t2.normalize();
    const OrbitSystem<Engine> doubled = sys.doubled();
    const Corrector<OrbitSystem<Engine>> corr2(doubled, o_.corrector_iterations);
    for (double eps : {1e-3, 1e-4, 1e-2, 1e-5}) {
      Attempt a = corr2.solve(af.s.x + eps * t2, t2, t2.dot(af.s.x) + eps);
      if (!a.ok) continue;
      // Not the P orbit traversed twice: its P-residual is far from zero.
      const Sample single = sys.sample(a.s.x, false);
      if (single.ok && single.norm < 1e3) continue;
      run(doubled, std::move(a.s), t2, id, depth - 1, static_cast<int>(f));
      return;
    }
  }

  const ContinuationOptions& o_;
  ContinuationResult& out_;
  int reseats_ = 0;  // branches continued with another resolved chatter count
};

// The cascade: the first flip of the start branch, then the first flip of the branch
// doubled there, and so on.
void cascade_of(ContinuationResult& r) {
  int branch = 0;
  while (branch >= 0 && static_cast<std::size_t>(branch) < r.branches.size()) {
    int next = -1;
    for (const Bifurcation& b : r.bifurcations)
      if (b.branch == branch && b.type == SpecialPoint::flip) {
        r.cascade.push_back(b.value);
        next = b.switched_to;
        break;
      }
    branch = next;
  }
  const std::size_t n = r.cascade.size();
  if (n >= 3) {
    const double a = r.cascade[n - 3], b = r.cascade[n - 2], c = r.cascade[n - 1];
    r.feigenbaum_ratio = (b - a) / (c - b);
  }
}

}  // namespace

template <LinearisableEngine Engine>
ContinuationResult continue_orbit(const EngineFamily<Engine>& engine_at, const PeriodicOrbit& start, double lambda0,
                                  const ContinuationOptions& options) {
  if (!start.converged) throw NumericalError("continuation: the start orbit is not converged (" + start.failure + ")");
  if (!(options.from != options.to)) throw std::invalid_argument("continuation: from == to");
  ContinuationResult out;
  const double scale = options.parameter_scale > 0 ? options.parameter_scale : std::fabs(options.to - options.from);
  const Engine engine0 = engine_at(lambda0);
  const TangentModel model0 = engine0.linearisation();
  OrbitSystem<Engine> sys(engine_at, model0, start.foot, start.impacts, start.cycles, scale,
                          std::min(options.from, options.to), std::max(options.from, options.to), options);
  // The start point with its derivatives: a corrector at lambda0 fixed.
  Eigen::VectorXd e = Eigen::VectorXd::Zero(sys.n());
  e(sys.n() - 1) = 1;
  const Corrector<OrbitSystem<Engine>> corr(sys, options.corrector_iterations);
  Attempt a = corr.solve(sys.x_of(start.z, lambda0), e, lambda0 / scale);
  if (!a.ok) throw NumericalError("continuation: the start orbit does not converge at the start value (" + a.failure + ")");
  const Eigen::VectorXd direction = (options.to > options.from ? 1.0 : -1.0) * e;
  Tracer<Engine> tracer(options, out);
  tracer.run(sys, std::move(a.s), direction, -1, options.switch_depth, -1);
  cascade_of(out);
  return out;
}

template ContinuationResult continue_orbit(const EngineFamily<RigidEngine>&, const PeriodicOrbit&, double,
                                           const ContinuationOptions&);

}  // namespace gallop
