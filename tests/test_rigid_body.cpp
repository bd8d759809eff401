// Mass properties of stator plus patch (rigid_body.hpp) against hand formulas.
#include "catch_compat.hpp"

#include "gallop/beam/rigid_body.hpp"

using namespace gallop;

TEST_CASE("nominal body: mass, centre of mass, pitch inertia", "[rigid_body]") {
  const Design d;
  const double ms = 7850.0 * 28e-3 * 10e-3 * 5e-3;       // stator
  const double mp = 7700.0 * 15.45e-3 * 10e-3 * 0.5e-3;  // patch
  const auto p = mass_properties(d);
  CHECK(p.body.mass_kg == Approx(ms + mp).epsilon(1e-14));
  CHECK(p.body.com_x_m == Approx(14e-3).epsilon(1e-14));  // centred patch
  const double zg = (ms * 2.5e-3 + mp * 5.25e-3) / (ms + mp);
  CHECK(p.com_height_m == Approx(zg).epsilon(1e-14));
  // Hand formula, a different route: inertia about the stator's bottom-left corner O,
  // then shift to G: I_G = I_O - m |OG|^2.
  const double io = ms * ((28e-3 * 28e-3 + 5e-3 * 5e-3) / 12 + 14e-3 * 14e-3 + 2.5e-3 * 2.5e-3) +
                    mp * ((15.45e-3 * 15.45e-3 + 0.5e-3 * 0.5e-3) / 12 + 14e-3 * 14e-3 + 5.25e-3 * 5.25e-3);
  const double ig = io - (ms + mp) * (14e-3 * 14e-3 + zg * zg);
  CHECK(p.body.pitch_inertia_kgm2 == Approx(ig).epsilon(1e-10));
  CHECK(rigid_body(d).mass_kg == p.body.mass_kg);
}

TEST_CASE("massless patch leaves the stator block and an offset patch moves the centre", "[rigid_body]") {
  Design d;
  d.pzt.density = 0;
  const auto bare = rigid_body(d);
  const double ms = 7850.0 * 28e-3 * 10e-3 * 5e-3;
  CHECK(bare.mass_kg == Approx(ms).epsilon(1e-14));
  CHECK(bare.pitch_inertia_kgm2 == Approx(ms * (28e-3 * 28e-3 + 5e-3 * 5e-3) / 12).epsilon(1e-12));

  Design e;
  e.pzt.start = 0;  // patch flush with the x = 0 end
  const auto off = rigid_body(e);
  const double mp = 7700.0 * 15.45e-3 * 10e-3 * 0.5e-3;
  CHECK(off.com_x_m == Approx((ms * 14e-3 + mp * 0.5 * 15.45e-3) / (ms + mp)).epsilon(1e-13));
  CHECK(off.com_x_m < 14e-3);
  CHECK(off.pitch_inertia_kgm2 > 0);
}
