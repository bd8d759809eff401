#pragma once
// Calibration of the vibration amplitude, the thesis' own method: its laser-Doppler scan
// (model.md s.7: feet 0.3-0.6 um, ends about 3 um, centre 0.16-0.18 um at 30 V) set the
// loss parameter. One design key is solved so that one measured amplitude is reproduced:
//
//   drive.amplitude_scale  (the amplitude is linear in it: solved in closed form)
//   damping.zeta           (the resonant amplitude falls as zeta grows: bisection in log zeta)
//
// The amplitudes are the beam's steady response at the drive (analyze()); the amplitude
// at the ends or the centre is that of a foot placed there.
#include <string>
#include <vector>

#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"

namespace gallop {

// What is measured: the feet's mean amplitude, one foot's, the mean of both ends' or the
// centre's (x = L/2). Parsed from "feet.amplitude", "feet.amplitude[i]", "end.amplitude",
// "centre.amplitude"; InputError naming the text otherwise.
struct AmplitudeTarget {
  enum class Where { feet, foot, ends, centre } where = Where::feet;
  int foot = 0;         // Where::foot
  double metres = 0;    // the amplitude to reproduce, > 0
  std::string name;     // as given ("feet.amplitude", ...)
};
AmplitudeTarget parse_amplitude_target(const std::string& quantity, double metres);
// The names above, for messages.
const char* amplitude_target_names();

// The amplitude `target` measures on `design` (m). Crawler only (InputError otherwise).
double measured_amplitude(const Design& design, const AmplitudeTarget& target);

struct Calibration {
  std::string key;          // the key solved (drive.amplitude_scale | damping.zeta)
  double value = 0;         // its value
  double previous = 0;      // its value before
  double amplitude_m = 0;   // the target's amplitude at the solution
  int evaluations = 0;      // beam analyses
  Design design;            // the base with the key set
  BeamResponse response;    // analyze(design)
};

// Solves `adjust` (drive.amplitude_scale or damping.zeta) so that measured_amplitude()
// equals target.metres (relative 1e-12 for the scale, 1e-10 for zeta). Throws InputError
// naming the target when no value in the key's range reaches it (the reachable range is
// stated), or naming `adjust` when it is not one of the two.
Calibration calibrate_amplitude(const Design& base, const AmplitudeTarget& target, const std::string& adjust);

}  // namespace gallop
