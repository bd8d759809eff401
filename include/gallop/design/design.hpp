#pragma once
// The device as value types, SI units. A default-constructed Design is the thesis'
// Paper I model of docs/model.md s.1 (Table 1, misprints corrected; rigid floor, zeta =
// 0.001, uncalibrated): the library's reference. The tool's default design, the device as
// measured, is device_design() (device.hpp).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace gallop {

inline constexpr double standard_gravity = 9.80665;  // m/s^2

enum class ModelKind { crawler, table };
enum class BeamKind { analytic, fe };
enum class ContactModel { rigid, compliant };
// The tangential side of a compliant contact (model.md s.7): none (the foot grips or
// slides at once) or Mindlin's elastic spring, capped by Coulomb. Unset: Mindlin's on a
// compliant floor (and nothing asked of a rigid one).
enum class TangentialModel { unset, rigid, mindlin };

struct Stator {
  double length = 28e-3;            // m
  double width = 10e-3;             // m
  double thickness = 5e-3;          // m
  double youngs_modulus = 170e9;    // Pa
  double density = 7850.0;          // kg/m^3
  double poisson = 0.3;             // -
};

struct Patch {  // the PZT layer bonded on top of the stator
  double length = 15.45e-3;         // m
  double thickness = 0.5e-3;        // m
  double youngs_modulus = 61e9;     // Pa (PZT-5A, 1/s11^E)
  double density = 7700.0;          // kg/m^3
  double d31 = -171e-12;            // m/V
  double start = std::numeric_limits<double>::quiet_NaN();  // m from the end; NaN = centred
};

struct Feet {
  std::vector<double> positions = {8.0e-3, 23.1e-3};  // m from the stator's end
  std::vector<double> fractions;                       // x/L; non-empty replaces positions
  int count = 2;  // how many feet positions (or fractions) must list: 1 asks for a one-foot crawler
  double radius = 0.5e-3;                              // m, foot tip radius (compliant contact)
  // m, the foot's own height below the stator's bottom face: its tip is at depth
  // c = h/2 + height below the neutral axis and moves horizontally by c w'(x) (model.md
  // s.7). The thesis gives no foot dimensions (Paper I Table 1 lists none): 0 puts the
  // tip on the bottom fibre.
  double height = 0.0;
};

struct Drive {
  double voltage = 30.0;   // V amplitude
  int mode = 1;            // drive at the natural frequency of this mode (frequency order)
  double frequency = std::numeric_limits<double>::quiet_NaN();  // Hz; set = overrides mode
  double amplitude_scale = 1.0;  // calibration factor on the feet's amplitude (model.md s.2)
};

struct Damping {
  double zeta = 0.001;  // modal damping ratio of the free stator, every mode
  // Modal damping ratio the device adds as driven (its feet on the floor, the PZT's
  // high-field losses at the drive level): the LDV calibration (model.md s.2,
  // `gallop calibrate`). Every mode is damped by zeta + added_zeta.
  double added_zeta = 0.0;
  double total() const { return zeta + added_zeta; }
};

struct Contact {
  ContactModel model = ContactModel::rigid;
  double restitution = 0.6;  // Newton's coefficient, 0 <= e < 1 (e > 0 with compliant contact)
  double stiffness = std::numeric_limits<double>::quiet_NaN();  // N/m^1.5; NaN = from floor
  TangentialModel tangential = TangentialModel::unset;  // compliant floors only
  // N/m per foot; NaN = Mindlin's 8 G* a at the foot's static load (hertz_contact.hpp).
  double tangential_stiffness = std::numeric_limits<double>::quiet_NaN();
};

struct Friction {  // Coulomb friction between the feet and the floor (model.md s.7)
  // Static = kinetic coefficient; NaN = the floor preset's (floor_presets.hpp: the
  // thesis' tilt-test values, Paper II Table 4).
  double coefficient = std::numeric_limits<double>::quiet_NaN();
};

struct Floor {
  std::string material = "delrin";  // preset for the two values below (floor_presets.hpp)
  double youngs_modulus = std::numeric_limits<double>::quiet_NaN();  // Pa; NaN = the preset's
  double poisson = std::numeric_limits<double>::quiet_NaN();         // -;  NaN = the preset's
};

struct TableLimit {  // model.kind = table: one foot on a sinusoidally vibrating table
  double gamma = 2.0;        // peak table acceleration / g
  double frequency = 30e3;   // Hz
  double mass = 1e-3;        // kg (only the compliant contact needs it)
  // Peak horizontal table acceleration / g, in phase with the vertical one: the table
  // then vibrates along a straight inclined line (the vibratory conveyor, model.md s.7).
  double tangential_gamma = 0.0;
};

struct Initial {
  double height = 13.75e-6;   // m above rest
  double velocity = 0.0;      // m/s
  double pitch = 0.0;         // rad
  double pitch_rate = 0.0;    // rad/s
  double phase = 0.0;         // drive phase omega t at release, rad in [0, 2 pi)
};

struct Load {  // a constant horizontal force on the body (docs/load_and_power.md)
  // N, at the centre of mass, against the forward motion: a positive value pushes the body
  // toward -X (the body's X'' gets -force / m), so the crawler moving toward +X is loaded.
  double force = 0.0;
};

// Which input power efficiency divides by (docs/load_and_power.md): the model's (the
// patch's work on the modes) or the thesis' measured equivalent circuit's.
enum class InputPower { model, circuit };
struct Power {
  InputPower input = InputPower::model;
};

// What the drive must stay under; past them the CLI warns (docs/load_and_power.md).
struct Limits {
  // V/m, the PZT's field amplitude: a third of PZT-5A's coercive field, 14.9 kV/cm (CTS
  // 3195STD datasheet), a depoling margin for bipolar drive.
  double pzt_field = 14.9e5 / 3;
  // Pa, the stator's bending stress amplitude: the endurance (fatigue) limit of annealed
  // AISI 304 stainless steel, 240 MPa (typical mill data).
  double stator_stress = 240e6;
};

struct ModelOptions {
  ModelKind kind = ModelKind::crawler;
  bool pitch = false;        // heave-only (thesis Paper I) or heave + pitch
  BeamKind beam = BeamKind::analytic;
  int modes = 5;             // modes summed in the steady response
  int fe_elements = 224;     // finite elements along the stator (model.beam = fe); 224 puts the first
                             // seven nominal modes within ~1.5e-4 of the mesh limit at ~15 ms
};

struct Design {
  ModelOptions model;
  Stator stator;
  Patch pzt;
  Feet feet;
  Drive drive;
  Damping damping;
  Contact contact;
  Friction friction;
  Floor floor;
  TableLimit table;
  Initial init;
  Load load;
  Power power;
  Limits limits;

  // Where the patch starts, with the centred default resolved.
  double patch_start() const {
    return std::isnan(pzt.start) ? 0.5 * (stator.length - pzt.length) : pzt.start;
  }
  // Foot positions in m, with feet.fractions resolved against the stator length.
  std::vector<double> foot_positions() const {
    if (feet.fractions.empty()) return feet.positions;
    std::vector<double> x;
    for (double f : feet.fractions) x.push_back(f * stator.length);
    return x;
  }
};

}  // namespace gallop
