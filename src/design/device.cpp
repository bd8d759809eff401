#include "gallop/design/device.hpp"

namespace gallop {

// Solved by `gallop calibrate --target feet.amplitude=0.45e-6` over device_design() with
// this key at 0 (tests/test_device_defaults.cpp checks that the calibration returns it).
const double device_added_zeta = 0.004529064241044044;

Design device_design() {
  Design d;
  d.damping.zeta = free_stator_zeta;
  d.damping.added_zeta = device_added_zeta;
  d.contact.model = ContactModel::compliant;  // the static Hertz sink is as large as the vibration
  d.floor.material = "delrin";
  return d;
}

Design thesis_paper1_design() { return Design{}; }

std::optional<Design> named_design(std::string_view name) {
  if (name == "device") return device_design();
  if (name == "thesis_paper1") return thesis_paper1_design();
  return std::nullopt;
}

}  // namespace gallop
