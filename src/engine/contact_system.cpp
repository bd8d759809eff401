#include "gallop/engine/contact_system.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace gallop {
namespace {

void require(bool condition, const char* what) {
  if (!condition) throw std::invalid_argument(std::string("contact system: ") + what);
}

}  // namespace

ContactSystem::ContactSystem(const Plant& plant, bool with_pitch, double e, double mu) {
  const int n = static_cast<int>(plant.feet.size());
  require(n >= 1 && n <= max_feet, "the plant must have one or two feet");
  require(plant.omega_rad_s > 0 && std::isfinite(plant.omega_rad_s), "the drive frequency must be positive and finite");
  require(plant.gravity >= 0 && std::isfinite(plant.gravity), "gravity must be non-negative and finite");
  require(plant.body.mass_kg > 0 && std::isfinite(plant.body.mass_kg), "the body mass must be positive and finite");
  require(!with_pitch || (plant.body.pitch_inertia_kgm2 > 0 && std::isfinite(plant.body.pitch_inertia_kgm2)),
          "heave + pitch needs a positive, finite pitch inertia");
  require(e >= 0 && e < 1, "the restitution must be in [0, 1)");
  require(mu >= 0 && std::isfinite(mu), "the friction coefficient must be non-negative and finite");
  require(!with_pitch || mu == 0, "friction needs heave-only (the friction moment on pitch is not modelled)");
  for (const FootMotion& f : plant.feet)
    require(std::isfinite(f.amplitude_m) && std::isfinite(f.phase_rad) && std::isfinite(f.lever_m) &&
                std::isfinite(f.tangential_amplitude_m) && std::isfinite(f.tangential_phase_rad),
            "the feet's motion must be finite");

  feet = n;
  pitch = with_pitch;
  omega = plant.omega_rad_s;
  gravity = plant.gravity;
  mass = plant.body.mass_kg;
  inertia = plant.body.pitch_inertia_kgm2;
  inv_mass = 1.0 / mass;
  inv_inertia = pitch ? 1.0 / inertia : 0.0;
  restitution = e;
  friction = mu;
  for (int i = 0; i < n; ++i) {
    const FootMotion& f = plant.feet[static_cast<std::size_t>(i)];
    lever[i] = pitch ? f.lever_m : 0.0;
    amplitude[i] = f.amplitude_m;
    phase[i] = f.phase_rad;
    us[i] = f.amplitude_m * std::cos(f.phase_rad);
    uc[i] = f.amplitude_m * std::sin(f.phase_rad);
    amplitude_max = std::max(amplitude_max, std::fabs(f.amplitude_m));
    ts[i] = f.tangential_amplitude_m * std::cos(f.tangential_phase_rad);
    tc[i] = f.tangential_amplitude_m * std::sin(f.tangential_phase_rad);
  }
  delassus.n = n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) delassus.w[i][j] = inv_mass + lever[i] * lever[j] * inv_inertia;
}

double ContactSystem::length_scale() const { return amplitude_max + gravity / (omega * omega); }
double ContactSystem::speed_scale() const { return amplitude_max * omega + gravity / omega; }

StuckForces ContactSystem::stuck_forces(unsigned stuck) const {
  StuckForces f;
  if (stuck == 0) return f;
  if (stuck != 3u) {
    const int i = stuck & 1u ? 0 : 1;
    const Harmonic a = free_gap_acceleration(i);
    const double s = -1.0 / delassus.w[i][i];
    f.force[i] = Harmonic{a.c0 * s, a.s * s, a.c * s};
    return f;
  }
  // Both feet: the 2x2 system per component (constant, sine, cosine).
  const Harmonic a0 = free_gap_acceleration(0), a1 = free_gap_acceleration(1);
  std::array<double, max_feet> z{};
  bool ok = detail::solve_block(delassus, {a0.c0, a1.c0}, 3u, z);
  f.force[0].c0 = z[0];
  f.force[1].c0 = z[1];
  ok = detail::solve_block(delassus, {a0.s, a1.s}, 3u, z) && ok;
  f.force[0].s = z[0];
  f.force[1].s = z[1];
  ok = detail::solve_block(delassus, {a0.c, a1.c}, 3u, z) && ok;
  f.force[0].c = z[0];
  f.force[1].c = z[1];
  f.ok = ok;
  return f;
}

}  // namespace gallop
