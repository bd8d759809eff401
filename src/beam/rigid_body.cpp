#include "gallop/beam/rigid_body.hpp"

#include <array>

namespace gallop {

namespace {
struct Block {
  double mass, x, z, length, thickness;  // centroid (x, z), extents along x and z
};
}  // namespace

MassProperties mass_properties(const Design& d) {
  const Stator& s = d.stator;
  const Patch& p = d.pzt;
  const std::array<Block, 2> blocks{{
      {s.density * s.width * s.thickness * s.length, 0.5 * s.length, 0.5 * s.thickness, s.length, s.thickness},
      {p.density * s.width * p.thickness * p.length, d.patch_start() + 0.5 * p.length,
       s.thickness + 0.5 * p.thickness, p.length, p.thickness},
  }};
  double m = 0, mx = 0, mz = 0;
  for (const auto& b : blocks) {
    m += b.mass;
    mx += b.mass * b.x;
    mz += b.mass * b.z;
  }
  const double xg = mx / m, zg = mz / m;
  double inertia = 0;
  for (const auto& b : blocks) {
    const double dx = b.x - xg, dz = b.z - zg;
    inertia += b.mass * ((b.length * b.length + b.thickness * b.thickness) / 12.0 + dx * dx + dz * dz);
  }
  MassProperties out;
  out.body.mass_kg = m;
  out.body.com_x_m = xg;
  out.body.pitch_inertia_kgm2 = inertia;
  out.com_height_m = zg;
  return out;
}

}  // namespace gallop
