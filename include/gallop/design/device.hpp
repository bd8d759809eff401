#pragma once
// The two reference designs, by name:
//   device         the tool's default: the crawler the thesis built and measured (model.md
//                  s.2 and s.7): the free stator's impedance-measured damping, the loss the
//                  LDV scan implies added to it, a Delrin floor and the contact model valid
//                  there (compliant, Mindlin's tangential spring, the floor's friction).
//   thesis_paper1  the thesis' Paper I model: Design{} (rigid floor, zeta = 0.001,
//                  uncalibrated amplitude). The regression, the bench regimes and the
//                  library's tests are written against it; studies/designs/thesis_paper1.toml
//                  is the same design as --config keys over the device.
#include <optional>
#include <string_view>

#include "gallop/design/design.hpp"

namespace gallop {

// The free stator's modal damping ratio of its forward (bending) mode, from the thesis'
// impedance analyzer (Paper II s.9.2: zeta = R1/2 sqrt(C1/L1) = 0.0012).
inline constexpr double free_stator_zeta = 0.0012;
// The modal damping ratio the driven device adds to it: `gallop calibrate --target
// feet.amplitude=0.45e-6` on the device (the LDV scan's feet, 0.3-0.6 um at 30 V).
extern const double device_added_zeta;

Design device_design();
Design thesis_paper1_design();

// "device" or "thesis_paper1"; nullopt for any other name.
std::optional<Design> named_design(std::string_view name);
inline constexpr const char* named_design_list = "device, thesis_paper1";

}  // namespace gallop
