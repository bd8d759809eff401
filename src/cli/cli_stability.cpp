#include "cli_stability.hpp"

#include <cmath>
#include <cstdio>

namespace gallop::cli {

nlohmann::json json_number(double v) {
  if (std::isfinite(v)) return v;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return nullptr;
}

void add_stability_json(nlohmann::json& j, const SimulationSummary& s) {
  const LyapunovEstimate& l = s.lyapunov;
  j["lyapunov"] = json_number(l.per_point);
  j["lyapunov_per_period"] = json_number(l.per_period);
  j["lyapunov_error"] = json_number(l.error);
  nlohmann::json spectrum = nlohmann::json::array();
  for (double x : l.spectrum) spectrum.push_back(json_number(x));
  j["lyapunov_spectrum"] = spectrum;
  j["lyapunov_superstable"] = l.superstable;
  j["lyapunov_points"] = l.points;
  const FloquetResult& f = s.floquet;
  nlohmann::json mult = nlohmann::json::array();
  for (const auto& m : f.multipliers) mult.push_back({{"re", m.real()}, {"im", m.imag()}, {"modulus", std::abs(m)}});
  j["floquet"] = mult;
  j["floquet_modulus_max"] = f.computed ? json_number(f.max_modulus) : nlohmann::json(nullptr);
  j["floquet_method"] = f.method;
  if (!f.note.empty()) j["floquet_note"] = f.note;
  if (!s.stability_note.empty()) j["stability_note"] = s.stability_note;
  if (j.contains("tolerance") && j["tolerance"].is_object()) {
    j["tolerance"]["lyapunov_zero"] = s.classification.options.lyapunov_zero;
    j["tolerance"]["lyapunov_sigmas"] = s.classification.options.lyapunov_sigmas;
  }
}

void print_stability(const SimulationSummary& s) {
  if (!s.stability_note.empty()) std::printf("stability      not computed: %s\n", s.stability_note.c_str());
  const LyapunovEstimate& l = s.lyapunov;
  if (l.computed) {
    if (l.superstable)
      std::printf("lyapunov       -inf (a sticking phase maps every perturbation to zero: superstable)\n");
    else
      std::printf("lyapunov       %.6g per section point (+/- %.2g), %.6g per drive period, over %lld points\n",
                  l.per_point, l.error, l.per_period, static_cast<long long>(l.points));
  }
  const FloquetResult& f = s.floquet;
  if (f.computed) {
    std::printf("floquet        ");
    for (const auto& m : f.multipliers) std::printf("%.6g%+.6gi  ", m.real(), m.imag());
    std::printf("(max modulus %.6g, %s)\n", f.max_modulus, f.method.c_str());
  }
}

}  // namespace gallop::cli
