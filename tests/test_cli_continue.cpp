// `gallop continue` end to end (architecture.md): the branch CSV and the JSON contract on
// the table limit, whose period-1 orbit folds at the closed-form Gamma_1 = pi (1-e)/(1+e)
// and flips at Gamma_1,PD; bad input exits 2 with one line naming the culprit and
// touches no file.
#include "catch_compat.hpp"

#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

using namespace gallop::test;

namespace {

// Released near the period-1 orbit (at rest it settles on a chattering, sticking one).
const std::string table = " --set model.kind=table --set contact.restitution=0.5 --set table.gamma=1.3"
                          " --set init.height=1e-10 --set init.velocity=1.6e-4";
const double e = 0.5;
const double gamma_1 = std::numbers::pi * (1 - e) / (1 + e);
const double gamma_1_pd = std::sqrt(gamma_1 * gamma_1 + std::pow(2 * (1 + e * e) / ((1 + e) * (1 + e)), 2));

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream ss(line);
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

TEST_CASE("continue writes the branch CSV and JSON with the fold and the flip of the table limit", "[cli][continuation]") {
  const std::string dir = scratch_dir();
  const std::string out = dir + "/branch.csv";
  auto r = run_cli("continue" + table + " --vary table.gamma=1.3:0.8 --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["bifurcations"].size() == 1);
  CHECK(j["bifurcations"][0]["type"] == "fold");
  CHECK(std::fabs(j["bifurcations"][0]["value"].get<double>() - gamma_1) / gamma_1 < 1e-8);
  CHECK(j["branches"][0]["end"] == "interval");
  CHECK(j["feigenbaum_ratio"].is_null());
  const std::string text = slurp(out);
  CHECK(text.rfind("# gallop continue", 0) == 0);
  CHECK(count_data_lines(text) == j["points"].get<int>() + 1);
  std::istringstream in(without_comments(text));
  std::string header, line;
  std::getline(in, header);
  CHECK(header == "value,phase,velocity,pitch,pitch_rate,P,K,mult_re_0,mult_im_0,mult_re_1,mult_im_1,stable,special,branch,foot");
  int folds = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == 15);
    const double value = std::stod(f[0]), phase = std::stod(f[1]);
    // cos(phi) = Gamma_1 / Gamma on both parts of the branch.
    CHECK(std::cos(phase) == Approx(gamma_1 / value).epsilon(1e-9));
    CHECK(f[5] == "1");
    CHECK(f[6] == "1");
    CHECK((f[11] == "true") == (std::sin(phase) > 0));  // the node above the fold, the saddle below
    folds += f[12] == "fold";
  }
  CHECK(folds == 1);

  // Upward: the flip at Gamma_1,PD, printed as a table without --json.
  r = run_cli("continue" + table + " --vary table.gamma=1.3:1.7 --out " + out);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("flip") != std::string::npos);
  r = run_cli("continue" + table + " --vary table.gamma=1.3:1.7 --json --out " + out);
  const auto j2 = nlohmann::json::parse(r.out);
  REQUIRE(j2["bifurcations"].size() == 1);
  CHECK(j2["bifurcations"][0]["type"] == "flip");
  CHECK(std::fabs(j2["bifurcations"][0]["value"].get<double>() - gamma_1_pd) / gamma_1_pd < 1e-8);
}

TEST_CASE("continue --switch follows the doubled branches and reports Feigenbaum's ratio", "[cli][continuation]") {
  const std::string out = scratch_dir() + "/cascade.csv";
  auto r = run_cli("continue" + table + " --vary table.gamma=1.3:2 --switch 3 --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["cascade"].size() == 4);
  CHECK(std::fabs(j["cascade"][0].get<double>() - gamma_1_pd) / gamma_1_pd < 1e-8);
  REQUIRE(j["feigenbaum_ratio"].is_number());
  CHECK(std::fabs(j["feigenbaum_ratio"].get<double>() - 4.6692016) / 4.6692016 < 0.05);
  REQUIRE(j["branches"].size() == 4);
  CHECK(j["branches"][3]["period"] == 8);
  // The CSV tells the branches apart; the table prints the ratio.
  CHECK(slurp(out).find(",8,8,") != std::string::npos);
  // --section: P rows per branch point, 1 + 2 + 4 + 8 per point of each branch.
  const std::string sec = scratch_dir() + "/cascade_section.csv";
  r = run_cli("continue" + table + " --vary table.gamma=1.3:2 --switch 3 --json --out " + out + " --section " + sec);
  REQUIRE(r.exit_code == 0);
  const auto j3 = nlohmann::json::parse(r.out);
  long long expected = 0;
  for (const auto& b : j3["branches"]) expected += b["points"].get<long long>() * b["period"].get<long long>();
  const std::string sec_text = slurp(sec);
  CHECK(sec_text.rfind("# gallop continue section", 0) == 0);
  CHECK(count_data_lines(sec_text) == expected + 1);
  CHECK(without_comments(sec_text).rfind("point,branch,value,impact,phase,velocity,pitch,pitch_rate,foot\n", 0) == 0);
  r = run_cli("continue" + table + " --vary table.gamma=1.3:2 --switch 3 --out " + out);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("Feigenbaum ratio") != std::string::npos);
}

TEST_CASE("continue --out writes every section point of a P-impact orbit, each the flight and impact of the last",
          "[cli][continuation]") {
  // The cascade to the 4/4 branch: rows carry phase_k, velocity_k, ... for k < P (empty
  // beyond), and on the table (s = A sin(omega t), A = Gamma g / omega^2) each point is the
  // closed-form image of the one before: the parabola from s(phi_k) with Y' = v_k lands on
  // the table at phi_{k+1} after tau = (phi_{k+1} - phi_k + 2 pi n) / omega, and Newton's law
  // gives v_{k+1} = (1 + e) s'(phi_{k+1}) - e (v_k - g tau); the last point returns to the first.
  const std::string out = scratch_dir() + "/points.csv";
  auto r = run_cli("continue" + table + " --vary table.gamma=1.3:1.75 --switch 2 --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  std::istringstream in(without_comments(slurp(out)));
  std::string header, line;
  std::getline(in, header);
  const auto names = split(header);
  REQUIRE(names.size() == 15 + 3 * 5);
  CHECK(names[15] == "phase_1");
  CHECK(names.back() == "foot_3");
  const double g = 9.80665, omega = 2 * std::numbers::pi * 30000.0;
  int rows_by_p[5] = {0, 0, 0, 0, 0};
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == names.size());
    const int p = std::stoi(f[5]);
    REQUIRE((p == 1 || p == 2 || p == 4));
    ++rows_by_p[p];
    const double gamma = std::stod(f[0]), a = gamma * g / (omega * omega);
    std::vector<double> phi{std::stod(f[1])}, v{std::stod(f[2])};
    for (int k = 1; k < 4; ++k) {
      const std::size_t c = 15 + 5 * static_cast<std::size_t>(k - 1);
      if (k >= p) {
        for (std::size_t i = c; i < c + 5; ++i) CHECK(f[i].empty());
        continue;
      }
      phi.push_back(std::stod(f[c]));
      v.push_back(std::stod(f[c + 1]));
      CHECK(f[c + 4] == "0");
    }
    for (int k = 0; k < p; ++k) {
      const double p0 = phi[k], v0 = v[k], p1 = phi[(k + 1) % p], v1 = v[(k + 1) % p];
      // The flight of n whole periods plus the phase difference that best lands on the table.
      double best = 1e300, tau_best = 0;
      for (int n = 0; n <= 3; ++n) {
        const double tau = (p1 - p0 + 2 * std::numbers::pi * n) / omega;
        if (tau <= 0) continue;
        const double miss = a * std::sin(p0) + v0 * tau - 0.5 * g * tau * tau - a * std::sin(p1);
        if (std::fabs(miss) < std::fabs(best)) best = miss, tau_best = tau;
      }
      CAPTURE(gamma, p, k);
      CHECK(std::fabs(best) < 1e-9 * a);
      const double v_next = (1 + e) * a * omega * std::cos(p1) - e * (v0 - g * tau_best);
      CHECK(std::fabs(v_next - v1) < 1e-8 * std::fabs(v1));
    }
  }
  CHECK(rows_by_p[1] > 0);
  CHECK(rows_by_p[2] > 0);
  CHECK(rows_by_p[4] > 0);

  // read_branch (tools/gallop_tools/readers.py) gives each row its P points, the --section file's.
  const std::string sec = scratch_dir() + "/points_section.csv";
  r = run_cli("continue" + table + " --vary table.gamma=1.3:1.75 --switch 2 --json --out " + out + " --section " + sec);
  REQUIRE(r.exit_code == 0);
  const std::string script = scratch_dir() + "/read_branch.py";
  {
    std::ofstream py(script);
    py << "import csv, sys\n"
          "sys.path.insert(0, sys.argv[1])\n"
          "from gallop_tools import readers\n"
          "_, rows = readers.read_branch(sys.argv[2])\n"
          "sec = [r for r in csv.DictReader(l for l in open(sys.argv[3]) if not l.startswith('#'))]\n"
          "assert len(sec) == sum(int(r['P']) for r in rows), (len(sec), len(rows))\n"
          "for s in sec:\n"
          "    p = rows[int(s['point'])]['points'][int(s['impact'])]\n"
          "    assert p['phase'] == float(s['phase']) and p['velocity'] == float(s['velocity']), (s, p)\n"
          "    assert p['foot'] == int(s['foot'])\n"
          "print('read_branch', len(rows), len(sec))\n";
  }
  const std::string cmd = "python3 " + script + " " + std::string(GALLOP_SOURCE_DIR) + "/tools " + out + " " + sec +
                          " > " + scratch_dir() + "/read_branch.out 2>&1";
  const int rc = std::system(cmd.c_str());
  INFO(slurp(scratch_dir() + "/read_branch.out"));
  CHECK(rc == 0);
}

TEST_CASE("continue --vary2 --follow flip writes the flip curve Gamma_1_PD(e)", "[cli][continuation]") {
  const std::string out = scratch_dir() + "/flip_curve.csv";
  auto r = run_cli("continue" + table +
                   " --vary table.gamma=1.2:1.7 --vary2 contact.restitution=0.5:0.65 --follow flip --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["end"] == "interval");
  std::istringstream in(without_comments(slurp(out)));
  std::string header, line;
  std::getline(in, header);
  CHECK(header == "value,value2,phase,velocity,pitch,pitch_rate,P,K,mult_re_0,mult_im_0,mult_re_1,mult_im_1");
  int rows = 0;
  double last_e = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    REQUIRE(f.size() == 12);
    const double gamma = std::stod(f[0]), ee = std::stod(f[1]);
    const double gn = std::numbers::pi * (1 - ee) / (1 + ee), b = 2 * (1 + ee * ee) / ((1 + ee) * (1 + ee));
    const double pd = std::sqrt(gn * gn + b * b);
    CAPTURE(gamma, ee);
    CHECK(std::fabs(gamma - pd) / pd < 1e-8);
    CHECK(std::stod(f[8]) == Approx(-1).margin(1e-6));
    last_e = ee;
    ++rows;
  }
  CHECK(rows == j["points"].get<int>());
  CHECK(rows >= 10);
  CHECK(last_e == Approx(0.65).epsilon(1e-12));
}

TEST_CASE("continue --guess starts Newton from the given section point: the table's period-1 orbit",
          "[cli][continuation]") {
  // The period-1 orbit of the table at Gamma: cos(phi) = Gamma_1 / Gamma, sin(phi) > 0 for
  // the stable one (the branch test above), post-impact velocity g pi / omega; Newton
  // from 1 % off finds it.
  const std::string out = scratch_dir() + "/guess.csv";
  const double g = 9.80665, omega = 2 * std::numbers::pi * 30000.0, gamma = 1.3;
  const double phi = std::acos(gamma_1 / gamma), v = std::numbers::pi * g / omega;
  auto r = run_cli("continue" + table + " --vary table.gamma=1.3:1.4 --orbit 1/1 --guess 0:" +
                   std::to_string(phi + 0.01) + ":" + std::to_string(v * 1.01) + " --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(std::fabs(j["start"]["phase"].get<double>() - phi) < 1e-9);
  CHECK(std::fabs(j["start"]["velocity"].get<double>() - v) < 1e-9 * v);
  CHECK(j["start"]["stable"] == true);
}

TEST_CASE("continue starts on a simulated orbit that chatters into sticking: Newton's P counts its impacts",
          "[cli][continuation][sticking]") {
  // Released at rest at Gamma = 1.3 the ball settles on complete chattering (lift-off where
  // Gamma sin(phi) = 1, a flight, a chatter summed into sticking); the classifier's P counts
  // the stick among its section points, the return map only impacts: P for Newton is the
  // number of impact events one drive period of the simulated run holds.
  const std::string t = " --set model.kind=table --set contact.restitution=0.5 --set table.gamma=1.3";
  const std::string ev = scratch_dir() + "/stick_events.csv", out = scratch_dir() + "/stick.csv";
  auto s = run_cli("simulate" + t + " --json --events " + ev);
  REQUIRE(s.exit_code == 0);
  const auto js = nlohmann::json::parse(s.out);
  REQUIRE(js["class"] == "periodic");
  REQUIRE(js["sticks"] == true);
  REQUIRE(js["cycles"] == 1);
  // Impacts in the run's last whole drive period (cycle column).
  std::istringstream in(without_comments(slurp(ev)));
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<long long, std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = split(line);
    rows.emplace_back(std::stoll(f[1]), f[4]);
  }
  REQUIRE(!rows.empty());
  const long long last = rows.back().first - 1;
  int impacts = 0;
  for (const auto& [cycle, kind] : rows) impacts += cycle == last && kind == "impact";
  CHECK(impacts >= 5);
  auto r = run_cli("continue" + t + " --vary table.gamma=1.3:1.35 --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["start"]["period"] == impacts);
  CHECK(j["start"]["cycles"] == 1);
  CHECK(j["start"]["stable"] == true);
}

TEST_CASE("a chattering orbit's branch goes on where the resolved chatter count changes, without a special point",
          "[cli][continuation][sticking]") {
  // Complete chattering on the table (e = 0.5) from Gamma = 1.3 upward: the return map
  // resolves 11 impacts before the chatter tail is summed, 12 past Gamma ~ 1.4286. The
  // orbit sticks on both sides, so the branch goes on with P = 12 and no grazing is
  // reported. Checked by simulation, released at rest on the table at phase 0.5 (where it
  // is held: Gamma sin 0.5 < 1): periodic over one period, sticking, with the classifier's
  // P one more than the branch's (it counts the stick) on each branch, and the count
  // changing across the branch's end, 1e-6 relative either side.
  const std::string t = " --set model.kind=table --set contact.restitution=0.5 --set table.gamma=1.3";
  const std::string out = scratch_dir() + "/chatter.csv";
  auto r = run_cli("continue" + t + " --vary table.gamma=1.3:1.48 --json --out " + out);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["branches"].size() == 2);
  CHECK(j["branches"][0]["period"] == 11);
  CHECK(j["branches"][0]["end"] == "chatter count: 11 -> 12 impacts");
  CHECK(j["branches"][1]["period"] == 12);
  CHECK(j["branches"][1]["parent"] == 0);
  CHECK(j["branches"][1]["end"] == "interval");
  CHECK(j["bifurcations"].empty());
  // The branches' values from the CSV.
  std::istringstream in(without_comments(slurp(out)));
  std::string line;
  std::getline(in, line);
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  while (std::getline(in, line)) {
    const auto f = split(line);
    const int b = std::stoi(f[13]);
    REQUIRE((b == 0 || b == 1));
    lo[b] = std::min(lo[b], std::stod(f[0]));
    hi[b] = std::max(hi[b], std::stod(f[0]));
  }
  const double g = 9.80665, omega = 2 * std::numbers::pi * 30000.0;
  auto simulated = [&](double gamma) {
    const double a = gamma * g / (omega * omega);
    std::ostringstream cmd;
    cmd.precision(17);
    cmd << "simulate --set model.kind=table --set contact.restitution=0.5 --set table.gamma=" << gamma
        << " --set init.height=" << a * std::sin(0.5) << " --set init.velocity=" << a * omega * std::cos(0.5)
        << " --set init.phase=0.5 --json";
    auto s = run_cli(cmd.str());
    REQUIRE(s.exit_code == 0);
    return nlohmann::json::parse(s.out);
  };
  for (int b = 0; b < 2; ++b) {
    CAPTURE(b, lo[b], hi[b]);
    const auto js = simulated(0.5 * (lo[b] + hi[b]));
    CHECK(js["class"] == "periodic");
    CHECK(js["sticks"] == true);
    CHECK(js["cycles"] == 1);
    CHECK(js["period"] == 12 + b);
  }
  const double end = hi[0];
  CHECK(std::fabs(lo[1] - end) < 1e-9 * end);
  CHECK(simulated(end * (1 - 1e-6))["period"] == 12);
  CHECK(simulated(end * (1 + 1e-6))["period"] == 13);
}

namespace {

// The heave-only crawler's single-foot 1/K gait of foot p in closed form (model.md s.3, s.4),
// from `gallop modes` alone: foot i moves as u_i = V a_i sin(phi + psi_i) (V the drive
// voltage, a_i its amplitude per volt); while only foot p strikes, the body is the bouncing
// ball on the floor -u_p: every flight lasts T = 2 pi K / omega, leaves at v = g T / 2, and
// Newton's law at the strike, v + u_p' = -e (-v + u_p'), gives u_p'(phi) = -r v,
// r = (1-e)/(1+e). The stable orbit's strike phase: cos(phi + psi_p) = -V_K / V,
// phi + psi_p + pi = +acos(V_K / V), V_K the fold (Gamma_K); the flip at Gamma_K,PD.
struct SingleFootGait {
  int p = 0;
  double e = 0, omega = 0, g = 9.80665, v = 0;
  double a[2] = {}, psi[2] = {};
  double v_k = 0, v_pd = 0;  // fold, flip (V)
  SingleFootGait(const nlohmann::json& modes, double volts, int foot, long long k, double restitution)
      : p(foot), e(restitution) {
    omega = 2 * std::numbers::pi * modes["drive_frequency_hz"].get<double>();
    for (int i = 0; i < 2; ++i) {
      a[i] = modes["feet"][i]["amplitude_m"].get<double>() / volts;
      psi[i] = modes["feet"][i]["phase_rad"].get<double>();
    }
    const double kk = static_cast<double>(k), r = (1 - e) / (1 + e), b = 2 * (1 + e * e) / ((1 + e) * (1 + e));
    v = g * std::numbers::pi * kk / omega;
    v_k = r * v / (omega * a[p]);
    const double gk = std::numbers::pi * kk * r;
    v_pd = v_k * std::sqrt(gk * gk + b * b) / gk;
  }
  double u(int i, double V, double phi) const { return V * a[i] * std::sin(phi + psi[i]); }
  // The stable orbit's strike phase at V > V_K (acos(1 - x) = 2 asin(sqrt(x / 2)), x = 1 - V_K / V).
  double strike_phase(double V) const {
    return 2 * std::asin(std::sqrt(0.5 * (V - v_k) / V)) - psi[p] - std::numbers::pi;
  }
  // The other foot's smallest gap over the orbit struck at phi with rebound velocity vel, by
  // brute force: Y(t) = -u_p(phi) + vel t - g t^2 / 2 plus its own u, sampled 256 times a
  // period over the flight's first and last 3 periods (higher it is g T^2 / 8 clear) and at
  // the strikes themselves.
  double other_min_gap(double V, double phi, double vel, long long k) const {
    const int q = 1 - p;
    const double T = 2 * std::numbers::pi * static_cast<double>(k) / omega, period = 2 * std::numbers::pi / omega;
    auto gap = [&](double t) { return -u(p, V, phi) + vel * t - 0.5 * g * t * t + u(q, V, phi + omega * t); };
    double m = std::min(gap(0), gap(T));
    for (int n = 0; n <= 3 * 256; ++n) {
      const double t = period * n / 256.0;
      m = std::min({m, gap(t), gap(T - t)});
    }
    return m;
  }
  // The lower edge where the other foot's gap at the strike is zero on the stable branch
  // (bisection in V), or V_K when that gap stays positive there.
  double other_foot_edge() const {
    auto gap = [&](double V) { const double f = strike_phase(V); return u(1 - p, V, f) - u(p, V, f); };
    double lo = v_k, hi = v_pd;
    if (gap(lo) >= 0) return v_k;
    for (int it = 0; it < 200 && hi - lo > 0; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (gap(mid) < 0 ? lo : hi) = mid;
    }
    return hi;
  }
};

}  // namespace

TEST_CASE("continue finds the crawler's single-foot 1/K windows near 30 V where the table limit puts them",
          "[cli][continuation][crawler]") {
  // Heave-only, while only foot i strikes (once every K periods) the crawler is the
  // bouncing ball of model.md s.4 on foot i's motion, Gamma_i proportional to the
  // voltage, so the stable window is Gamma_K <= Gamma_i <= Gamma_K,PD. Continued from its
  // middle, down and up, it ends at the first special point either side: the flip at
  // Gamma_K,PD above; below, for foot 0 the fold at Gamma_K (foot 1 stays clear there), for
  // foot 1 a grazing where foot 0's gap at foot 1's strike reaches zero, 1-2 % of the
  // width above the fold (issue 30, item 25): both at their closed form (SingleFootGait).
  // Every stable point of the branch has the other foot above the floor all along its
  // orbit. `simulate` released on the orbit stays on it in the middle and not 3 widths past
  // the flip.
  const double g = 9.80665;
  auto md = run_cli("modes --set drive.voltage=30 --json");
  REQUIRE(md.exit_code == 0);
  const auto modes30 = nlohmann::json::parse(md.out);
  struct Window {
    int foot;
    long long k;
    double e;
    bool simulate;
  };
  for (const Window& w : {Window{0, 5810, 0.3, true}, Window{0, 12513, 0.6, false}, Window{1, 5234, 0.3, true},
                          Window{1, 5425, 0.3, false}}) {
    CAPTURE(w.foot, w.k, w.e);
    std::ostringstream es;
    es << " --set contact.restitution=" << w.e;
    const std::string set = es.str();
    const SingleFootGait gait(modes30, 30, w.foot, w.k, w.e);
    const double v_k = gait.v_k, v_pd = gait.v_pd, edge = gait.other_foot_edge();
    const double width = v_pd - v_k, mid = 0.5 * (v_k + v_pd);
    CAPTURE(v_k, v_pd, (edge - v_k) / width);
    // Foot 1's windows end above the fold where foot 0 meets the floor; foot 0's at the fold.
    CHECK((w.foot == 1 ? edge > v_k + 5e-3 * width : edge == v_k));
    const std::string out = scratch_dir() + "/window.csv";
    auto first_special = [&](double to) {
      std::ostringstream cmd;
      cmd.precision(17);
      cmd << "continue" << set << " --vary drive.voltage=" << mid << ":" << to << " --orbit 1/" << w.k
          << " --json --force --out " << out;
      auto r = run_cli(cmd.str());
      INFO(r.err);
      REQUIRE(r.exit_code == 0);
      const auto j = nlohmann::json::parse(r.out);
      CHECK(j["start"]["foot"] == w.foot);
      CHECK(j["start"]["stable"] == true);
      REQUIRE(!j["bifurcations"].empty());
      CHECK(j["bifurcations"][0]["branch"] == 0);
      // The other foot's smallest gap over every stable point's orbit, evaluated directly.
      std::istringstream in(without_comments(slurp(out)));
      std::string line;
      std::getline(in, line);
      int stable = 0;
      while (std::getline(in, line)) {
        const auto f = split(line);
        if (f[11] != "true") continue;
        ++stable;
        const double V = std::stod(f[0]), phi = std::stod(f[1]), vel = std::stod(f[2]);
        INFO(line);
        CHECK(std::stoi(f[14]) == w.foot);
        CHECK(gait.other_min_gap(V, phi, vel, w.k) >= -1e-15);
      }
      CHECK(stable > 2);
      return j;
    };
    const auto down = first_special(v_k - 2 * width);
    const auto up = first_special(v_pd + 2 * width);
    const std::string lower_kind = down["bifurcations"][0]["type"];
    const double lower = down["bifurcations"][0]["value"], upper = up["bifurcations"][0]["value"];
    CAPTURE(lower_kind, (lower - v_k) / width, (lower - edge) / width, (upper - v_pd) / width);
    CHECK(up["bifurcations"][0]["type"] == "flip");
    CHECK(std::fabs(upper - v_pd) < 1e-4 * width);
    CHECK(lower_kind == (w.foot == 0 ? "fold" : "grazing"));
    // The grazing to 1e-4 of the width; the fold to the map's rounding, which near the fold
    // moves the orbit by up to 1e-4 of the width (e = 0.3, 0.6).
    CHECK(std::fabs(lower - edge) < (w.foot == 0 ? 2e-4 : 1e-4) * width);
    if (!w.simulate) continue;
    // Released 1e-3 rad after the orbit's impact, on its flight.
    std::ostringstream mv;
    mv.precision(17);
    mv << "modes --set drive.voltage=" << mid << " --json";
    auto mm = run_cli(mv.str());
    REQUIRE(mm.exit_code == 0);
    const auto modes = nlohmann::json::parse(mm.out);
    const double omega = 2 * std::numbers::pi * modes["drive_frequency_hz"].get<double>();
    const double amp = modes["feet"][w.foot]["amplitude_m"], psi = modes["feet"][w.foot]["phase_rad"];
    const double phase = down["start"]["phase"], velocity = down["start"]["velocity"], dt = 1e-3 / omega;
    auto simulated = [&](double volts) {
      std::ostringstream cmd;
      cmd.precision(17);
      cmd << "simulate" << set << " --set drive.voltage=" << volts
          << " --set init.height=" << -amp * std::sin(phase + psi) + velocity * dt - 0.5 * g * dt * dt
          << " --set init.velocity=" << velocity - g * dt << " --set init.phase=" << phase + 1e-3 << " --json";
      auto r = run_cli(cmd.str());
      REQUIRE(r.exit_code == 0);
      const auto j = nlohmann::json::parse(r.out);
      return j["class"].get<std::string>() + " " + std::to_string(j["period"].get<int>()) + "/" +
             std::to_string(j["cycles"].get<long long>());
    };
    const std::string periodic = "periodic 1/" + std::to_string(w.k);
    CHECK(simulated(mid) == periodic);
    CHECK(simulated(v_pd + 3 * width) != periodic);
  }
}

TEST_CASE("continue gives no orbit with a foot through the floor: the issue's e = 0.3 stretch below foot 1's window",
          "[cli][continuation][crawler]") {
  // Issue 30, item 25: just below the lower edge of foot 1's 1/5425 window (foot 0's gap at
  // foot 1's strike negative, by the closed form), the map started on foot 1's strike with
  // foot 0 already below the floor, rising, and missed it: a stable 1/5425 orbit of foot 1
  // with foot 0 2.5e-11 m through the floor. Every row now has the other foot clear of the
  // floor over its whole orbit (evaluated directly), and none is a stable orbit of foot 1.
  auto md = run_cli("modes --set drive.voltage=30 --json");
  REQUIRE(md.exit_code == 0);
  const auto modes30 = nlohmann::json::parse(md.out);
  const double from = 30.072074754269978, to = 30.07207475;
  const SingleFootGait foot1(modes30, 30, 1, 5425, 0.3), foot0(modes30, 30, 0, 5425, 0.3);
  REQUIRE(foot1.other_foot_edge() > from);  // the stretch lies below the window's edge
  const double phi = foot1.strike_phase(from);
  REQUIRE(foot1.u(0, from, phi) - foot1.u(1, from, phi) < -2e-11);
  const std::string out = scratch_dir() + "/floor.csv";
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "continue --set contact.restitution=0.3 --vary drive.voltage=" << from << ":" << to
      << " --orbit 1/5425 --force --out " << out;
  auto r = run_cli(cmd.str());
  INFO(r.err);
  if (r.exit_code != 0) {
    CHECK(r.exit_code == 1);  // no 1/5425 orbit at all: nothing to continue
    return;
  }
  std::istringstream in(without_comments(slurp(out)));
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ++rows;
    INFO(line);
    const int foot = std::stoi(f[14]);
    const double V = std::stod(f[0]), ph = std::stod(f[1]), vel = std::stod(f[2]);
    CHECK_FALSE((foot == 1 && f[11] == "true"));
    CHECK((foot == 1 ? foot1 : foot0).other_min_gap(V, ph, vel, 5425) >= -1e-15);
  }
  CHECK(rows > 0);
}

TEST_CASE("continue --guess solves the crawler's alternating 2/K gait near 30 V, each strike the closed-form image "
          "of the last", "[cli][continuation][crawler]") {
  // The widest stable 2/K window at e = 0.3 (results/continuation/README.md), Newton
  // seeded with a section point of its orbit. Newton there needs the map's rounding
  // floor (dphi/dY' ~ 1e8 s/m). Heave-only, each flight is a parabola between the
  // heights -u_i and each strike Newton's law: foot 1's strike follows from foot 0's, and
  // foot 0's from foot 1's K periods after the first; the multipliers' product is e^4.
  const double e = 0.3, volts = 29.91331601723463;
  const long long k = 11387;
  const std::string set = " --set contact.restitution=0.3";
  const std::string out = scratch_dir() + "/alternating.csv";
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "continue" << set << " --vary drive.voltage=" << volts << ":" << volts + 1e-12 << " --orbit 2/" << k
      << " --guess 0:1.5707828212748385:0.9408133558553167 --max-steps 2 --json --out " << out;
  auto r = run_cli(cmd.str());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["start"]["stable"] == true);
  std::istringstream in(without_comments(slurp(out)));
  std::string header, line;
  std::getline(in, header);
  REQUIRE(std::getline(in, line));
  const auto f = split(line);
  REQUIRE(f.size() == 20);
  CHECK(f[14] == "0");
  CHECK(f[19] == "1");
  const std::complex<double> m0(std::stod(f[7]), std::stod(f[8])), m1(std::stod(f[9]), std::stod(f[10]));
  CHECK(std::abs(m0 * m1 - std::pow(e, 4)) < 1e-6);
  auto md = run_cli("modes" + set + " --set drive.voltage=29.91331601723463 --json");
  REQUIRE(md.exit_code == 0);
  const auto modes = nlohmann::json::parse(md.out);
  const double omega = 2 * std::numbers::pi * modes["drive_frequency_hz"].get<double>(), g = 9.80665;
  double amp[2], psi[2];
  for (int i = 0; i < 2; ++i) {
    amp[i] = modes["feet"][i]["amplitude_m"].get<double>();
    psi[i] = modes["feet"][i]["phase_rad"].get<double>();
  }
  auto u = [&](int i, double th) { return amp[i] * std::sin(th + psi[i]); };
  auto ud = [&](int i, double th) { return amp[i] * omega * std::cos(th + psi[i]); };
  const double th[2] = {std::stod(f[1]), std::stod(f[15])}, v[2] = {std::stod(f[2]), std::stod(f[16])};
  // Flight from strike a (foot a) to strike b (foot b): n whole periods plus the phase
  // difference, n the nearest to the ballistic 2 v / g.
  auto check = [&](int a, int b) {
    const double ballistic = 2 * v[a] / g * omega;
    const double d = std::fmod(th[b] - th[a] + 2 * std::numbers::pi * 10, 2 * std::numbers::pi);
    const double n = std::round((ballistic - d) / (2 * std::numbers::pi));
    const double tau = (d + 2 * std::numbers::pi * n) / omega;
    const double miss = -u(a, th[a]) + v[a] * tau - 0.5 * g * tau * tau + u(b, th[b]);
    CAPTURE(a, b, n, miss);
    CHECK(std::fabs(miss) < 1e-6 * amp[b]);
    const double before = v[a] - g * tau;
    const double after = -e * (before + ud(b, th[b])) - ud(b, th[b]);
    CHECK(std::fabs(after - v[b]) < 1e-8 * std::fabs(v[b]));
    return n;
  };
  const double n01 = check(0, 1), n10 = check(1, 0);
  // The two flights span K periods (plus the phases that close the loop).
  CHECK(std::llround(n01 + n10) + 1 == k);
}

TEST_CASE("continue refuses bad input with exit 2 naming it and touches no file", "[cli][continuation]") {
  const std::string dir = scratch_dir();
  const std::string fresh = dir + "/never_written.csv";
  const std::string kept = dir + "/kept.csv";
  write_file(kept, "# gallop continue version=old\nprecious\n");
  struct Case {
    std::string args, culprit;
  };
  const std::vector<Case> cases = {
      {"--vary model.kind=1:2", "model.kind"},                // not a numeric key
      {"--vary table.gamma=abc:2", "table.gamma"},            // FROM not a number
      {"--vary table.gamma=1.3:1.3", "FROM = TO"},            // empty interval
      {"--vary no.such_key=1:2", "no.such_key"},              // unknown key
      {"--vary table.gamma=1.3", "--vary"},                   // not KEY=FROM:TO
      // One impact every 4 periods needs Gamma >= Gamma_4 = 4 pi / 3 = 4.19: none at 1.3.
      {"--vary table.gamma=1.3:1.5 --orbit 1/4", "--orbit"},
      {"--vary table.gamma=1.3:1.5 --orbit x", "--orbit"},
      {"--vary table.gamma=1.3:1.5 --max-steps 1", "--max-steps"},
      {"--vary table.gamma=1.3:1.5 --step 0", "--step"},
      {"--vary table.gamma=1.3:1.5 --vary2 contact.restitution=0.5:0.6", "--vary2"},  // without --follow
      {"--vary table.gamma=1.3:1.5 --vary2 contact.restitution=0.5:0.6 --follow graze", "--follow"},
      {"--vary table.gamma=1.3:1.5 --vary2 table.gamma=0.5:0.6 --follow flip", "--vary2"},
      {"--vary table.gamma=1.3:1.5 --vary2 contact.restitution=0.5:1.5 --follow flip", "contact.restitution"},
      // No flip between 1.3 and 1.5: Gamma_1,PD = 1.527 at e = 0.5.
      {"--vary table.gamma=1.3:1.5 --vary2 contact.restitution=0.5:0.6 --follow flip", "--follow"},
      {"--vary table.gamma=1.3:1.5 --guess 0:1:0.1", "--guess"},                     // without --orbit
      {"--vary table.gamma=1.3:1.5 --orbit 1/1 --guess 0:1", "--guess"},             // malformed
      {"--vary table.gamma=1.3:1.5 --orbit 1/1 --guess 2:1:1e-4", "--guess"},        // no foot 2
      {"--vary table.gamma=1.3:1.5 --orbit 1/4 --guess 0:4.5:3.3e-4", "--guess"},    // no 1/4 orbit there
  };
  for (const Case& c : cases) {
    for (const std::string& out : {fresh, kept}) {
      CAPTURE(c.args, out);
      auto r = run_cli("continue" + table + " " + c.args + " --out " + out);
      CHECK(r.exit_code == 2);
      CHECK(r.err.find(c.culprit) != std::string::npos);
      CHECK(count_lines(r.err) == 1);
      CHECK_FALSE(std::filesystem::exists(fresh));
      CHECK(slurp(kept) == "# gallop continue version=old\nprecious\n");
    }
  }
  // On the crawler: a foot that does not exist, and a key that changes nothing there.
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"--vary 'feet.positions[2]=0.001:0.002'", "there is no foot 2"},
           {"--vary table.gamma=1:2", "varying it cannot change anything"}}) {
    CAPTURE(args);
    auto r = run_cli("continue " + args + " --out " + fresh);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(says) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(fresh));
  }
  // A file that is not a continuation CSV is replaced only with --force.
  const std::string other = dir + "/other.csv";
  write_file(other, "not a branch\n");
  auto r = run_cli("continue" + table + " --vary table.gamma=1.3:1.5 --out " + other);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--force") != std::string::npos);
  CHECK(slurp(other) == "not a branch\n");
  r = run_cli("continue" + table + " --vary table.gamma=1.3:1.5 --force --out " + other);
  CHECK(r.exit_code == 0);
  CHECK(slurp(other).rfind("# gallop continue", 0) == 0);
}
