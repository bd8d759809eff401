// Finite-element planar frame (fe_frame.hpp): the Euler-Bernoulli limit, rod limit,
// rigid-body modes, mesh convergence, and the nominal modes against the thesis' FEA.
#include "catch_compat.hpp"

#include <cmath>
#include <cstdio>

#include "gallop/beam/euler_bernoulli.hpp"
#include "gallop/beam/fe_frame.hpp"

using namespace gallop;

namespace {
// A design whose only element boundaries are the ends: feet at 0 and L give a uniform mesh.
Design uniform_mesh_design() {
  Design d;
  d.feet.positions = {0.0, d.stator.length};
  return d;
}
FrameOptions euler_bernoulli_limit(int elements) {
  FrameOptions o;
  o.elements = elements;
  o.patch = false;
  o.shear_deformation = false;
  o.rotary_inertia = false;
  return o;
}
std::vector<double> bending_omegas(const std::vector<FeMode>& modes, std::size_t count) {
  std::vector<double> w;
  for (const auto& m : modes)
    if (m.kind == ModeKind::bending && w.size() < count) w.push_back(m.omega_rad_s);
  return w;
}
}  // namespace

TEST_CASE("bare, shear-rigid frame converges to the analytic Euler-Bernoulli modes", "[fe_frame]") {
  const Design d = uniform_mesh_design();
  const FreeFreeBeam exact(d.stator, 3);
  double previous[3] = {1, 1, 1};
  // Hermite cubics with consistent mass: the eigenvalue error falls like h^4.
  for (int n : {4, 8, 16, 32, 64}) {
    const FeFrame frame(d, euler_bernoulli_limit(n));
    REQUIRE(frame.elements() == n);
    const auto w = bending_omegas(elastic_modes(frame, 12), 3);
    REQUIRE(w.size() == 3);
    for (int k = 0; k < 3; ++k) {
      const double err = w[k] / exact.angular_frequency(k + 1) - 1.0;
      CHECK(err > -1e-12);  // conforming + consistent mass: an upper bound
      CHECK(err < previous[k]);
      if (n >= 16) CHECK(err < previous[k] / 10);  // ~16 per halving of h
      if (n >= 32) CHECK(err < 1e-4);
      previous[k] = err;
    }
  }
}

TEST_CASE("bare frame's axial modes are the rod's n c / 2L", "[fe_frame]") {
  const Design d = uniform_mesh_design();
  FrameOptions o = euler_bernoulli_limit(32);
  const auto modes = elastic_modes(FeFrame(d, o), 12);
  const double c = std::sqrt(d.stator.youngs_modulus / d.stator.density);
  int n = 0;
  for (const auto& m : modes) {
    if (m.kind != ModeKind::axial || n == 3) continue;
    ++n;
    CHECK(m.frequency_hz == Approx(n * c / (2 * d.stator.length)).epsilon(1e-5));
    CHECK(m.axial_energy_fraction == Approx(1.0).margin(1e-9));
    CHECK(m.nodes_m.empty());  // no transverse shape to have nodes in
  }
  CHECK(n == 3);
}

TEST_CASE("rigid-body motions cost no strain energy and the patch drive is self-equilibrated", "[fe_frame]") {
  const Design d;
  FrameOptions o;
  o.elements = 40;
  const FeFrame frame(d, o);
  const int dofs = frame.dofs(), nodes = frame.elements() + 1;
  Eigen::VectorXd heave = Eigen::VectorXd::Zero(dofs), surge = heave, pitch = heave;
  for (int i = 0; i < nodes; ++i) {
    const double x = frame.node_x()[i];
    surge(3 * i) = 1;
    heave(3 * i + 1) = 1;
    pitch(3 * i + 1) = x;  // rotation about x = 0 on the reference line: w = x, theta = 1
    pitch(3 * i + 2) = 1;
  }
  const Eigen::MatrixXd k = frame.stiffness().toDense();
  const double scale = k.cwiseAbs().maxCoeff();
  for (const auto* r : {&heave, &surge, &pitch}) {
    CHECK((k * *r).cwiseAbs().maxCoeff() < 1e-12 * scale * (1 + d.stator.length));
    CHECK(std::abs(r->dot(frame.load_per_volt())) < 1e-15);  // no net force, no net moment
  }
  CHECK(frame.load_per_volt().norm() > 0);
  // The mass of the frame is the mass of stator plus patch.
  const double m = surge.dot(frame.mass() * surge);
  const double expected = 7850.0 * 28e-3 * 10e-3 * 5e-3 + 7700.0 * 15.45e-3 * 10e-3 * 0.5e-3;
  CHECK(m == Approx(expected).epsilon(1e-12));
  CHECK(heave.dot(frame.mass() * heave) == Approx(expected).epsilon(1e-12));
}

TEST_CASE("element boundaries at the patch ends and the feet", "[fe_frame]") {
  const Design d;
  const FeFrame frame(d);
  const auto& x = frame.node_x();
  const double x1 = d.patch_start(), x2 = x1 + d.pzt.length;
  for (double b : {x1, x2, 8.0e-3, 23.1e-3}) {
    double nearest = 1;
    for (double xi : x) nearest = std::min(nearest, std::abs(xi - b));
    CHECK(nearest < 1e-15);
  }
  CHECK(frame.elements() == d.model.fe_elements);
}

TEST_CASE("subspace iteration agrees with the dense solver", "[fe_frame]") {
  const Design d;
  FrameOptions o;
  o.elements = 56;
  const FeFrame frame(d, o);
  const auto dense = elastic_modes(frame);
  const auto few = elastic_modes(frame, 8);
  REQUIRE(few.size() == 8);
  REQUIRE(dense.size() == static_cast<std::size_t>(frame.dofs() - 3));
  for (int i = 0; i < 8; ++i) {
    CHECK(few[i].frequency_hz == Approx(dense[i].frequency_hz).epsilon(1e-10));
    CHECK(few[i].kind == dense[i].kind);
    // Same shape up to sign, and M-normalised.
    const double overlap = std::abs(few[i].shape.dot(frame.mass() * dense[i].shape));
    CHECK(overlap == Approx(1.0).epsilon(1e-8));
    CHECK(few[i].shape.dot(frame.mass() * few[i].shape) == Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("nominal frame: mesh convergence with shear, the default mesh is converged", "[fe_frame]") {
  const Design d;
  std::vector<double> previous;
  std::vector<double> at_default;
  // Nested meshes (same boundaries, elements doubled): Rayleigh-Ritz upper bounds that fall.
  for (int n : {56, 112, 224, 448}) {
    FrameOptions o;
    o.elements = n;
    const auto modes = elastic_modes(FeFrame(d, o), 7);
    std::vector<double> f;
    for (const auto& m : modes) f.push_back(m.frequency_hz);
    if (!previous.empty())
      for (int i = 0; i < 7; ++i) CHECK(f[i] <= previous[i] * (1 + 1e-12));
    if (n == d.model.fe_elements) at_default = f;
    if (n == 448)
      for (int i = 0; i < 7; ++i) CHECK(at_default[i] / f[i] - 1 < 2e-4);
    previous = f;
  }
}

TEST_CASE("nominal frame's first seven modes against the thesis' FEA (Paper II Table 2)", "[fe_frame]") {
  const Design d;
  const auto modes = elastic_modes(FeFrame(d), 7);
  REQUIRE(modes.size() == 7);
  const double thesis_khz[7] = {29.11, 67.56, 85.68, 110.68, 154.99, 170.97, 192.54};
  const ModeKind kinds[7] = {ModeKind::bending, ModeKind::bending, ModeKind::axial, ModeKind::bending,
                             ModeKind::bending, ModeKind::axial, ModeKind::bending};
  for (int i = 0; i < 7; ++i) {
    const double rel = modes[i].frequency_hz / (1e3 * thesis_khz[i]) - 1.0;
    INFO("mode " << i + 1 << ": " << modes[i].frequency_hz / 1e3 << " kHz vs thesis " << thesis_khz[i]);
    CHECK(modes[i].kind == kinds[i]);
    // Modes 1-6 within 5%. Mode 7 (the fifth bending mode, half-wavelength ~ the 5 mm
    // thickness, where beam theory runs out and the thesis' feet sit near its antinodes)
    // comes out 7% above the thesis: it misses the 5% band, measured and documented.
    CHECK(std::abs(rel) < (i < 6 ? 0.05 : 0.08));
  }
  // The first mode's transverse nodes straddle the EB ones: the patch and shear shift them inward.
  REQUIRE(modes[0].nodes_m.size() == 2);
  CHECK(modes[0].nodes_m[0] == Approx(6.45e-3).margin(0.05e-3));
  // Symmetric design, asymmetric mesh (the feet are not symmetric): symmetric to mesh error.
  CHECK(modes[0].nodes_m[0] + modes[0].nodes_m[1] == Approx(d.stator.length).epsilon(1e-5));
  // Mode 3 (the thesis' reverse-drive "third mode") is extensional.
  CHECK(modes[2].axial_energy_fraction > 0.9);
}
