#pragma once
// Periodicity of a settled motion from its event sequence (model.md s.5): the motion is
// periodic when the sequence of section points (impacts, chatter-to-stick, lift-offs)
// repeats after p points spanning a whole number k of drive periods, within a tolerance.
#include <cstdint>
#include <string>
#include <vector>

#include "gallop/analysis/section_point.hpp"

namespace gallop {

// The split of a non-repeating section by its largest Lyapunov exponent lambda (per
// section point, with standard error sigma; lyapunov.hpp) is split_aperiodic() below:
//   chaotic        lambda - k sigma > lambda_0  (positive beyond its error)
//   unsettled      lambda + k sigma < -lambda_0: the motion contracts onto an attractor
//                  it has not reached within the tolerance (a slowly converging orbit,
//                  or one longer than max_period points: "not settled within the run";
//                  -inf, a heave-only sticking phase, lands here)
//   quasiperiodic  otherwise: lambda within lambda_0 + k sigma of zero
//   aperiodic      no exponent (not computed, e.g. stability off or the tangent lost, or NaN): undecided
// with k = lyapunov_sigmas and lambda_0 = lyapunov_zero of ClassifyOptions.
enum class MotionClass : std::uint8_t {
  periodic,   // the section repeats with P impacts over K drive periods
  resting,    // every foot ends stuck and never lifts off again (compliant: only where
              // no foot vibrates vertically, see permanent_contact)
  aperiodic,  // enough points were kept and none repeats; chaotic or quasi-periodic undecided
  unsettled,  // the run ended (event or time bound) before enough points were kept, or
              // it is still contracting onto an attractor it has not reached
  chaotic,        // no repeat, largest Lyapunov exponent positive beyond its error
  quasiperiodic,  // no repeat, largest Lyapunov exponent zero within its error
  out_of_model,   // heave + pitch: |theta| passed the small-angle bound somewhere in the
                  // run, so the motion is the small-angle equations', not a crawler's
                  // (small_angle_class below)
  // Compliant contact: every foot stays in the floor through the kept window, no onset
  // or release: the body rides its Hertz contacts, forced by the drive (and slides along
  // the floor where friction moves it). Not at rest: the indentations follow the drive.
  // Vertically periodic at the drive period where the one-period stroboscopic orbit's
  // Floquet multipliers are inside the unit circle (simulate reports them).
  permanent_contact,
};
const char* to_string(MotionClass c);

// Why a run is unsettled (none for every other class):
//   run_ended    a bound (events, periods, the compliant engine's step budget) ended the
//                run before the kept window filled: raise the bound, or shorten the run
//   few_points   the window holds too few points to see a repeat (impacts <= repeats)
//   contracting  lambda < 0 beyond its error: converging onto an orbit not yet reached to
//                the tolerance: a longer transient settles it
//   superstable  lambda = -inf: a sticking phase in the window collapsed the tangent map
//                (the lift-off phase is fixed by the feet), but no repeat was seen: the
//                pattern is longer than max_period points or than the window
//   slow         an adaptive window (docs/windows.md): the section's distance to its own
//                repeat decayed geometrically to the window's end without reaching the
//                tolerance (a multiplier of modulus near 1): followed to max_impacts
enum class UnsettledReason : std::uint8_t { none, run_ended, few_points, contracting, superstable, slow };
const char* to_string(UnsettledReason r);

struct ClassifyOptions {
  double phase_tolerance = 1e-6;     // rad, on omega t mod 2 pi
  double velocity_tolerance = 1e-6;  // relative to the largest |velocity| kept
  int max_period = 64;               // longest pattern searched, in points
  int repeats = 3;                   // the pattern must repeat this many times at the end
  // Splitting a non-repeating section (split_aperiodic): the exponent per section point
  // counts as zero within lyapunov_zero, and as signed beyond lyapunov_sigmas errors.
  double lyapunov_zero = 0.02;
  double lyapunov_sigmas = 3.0;
  // Heave + pitch: the gaps g_i = Y + r_i theta + u_i are linear in theta (model.md s.3),
  // a small-angle model; a run whose |theta| exceeds this anywhere is out_of_model. The
  // same 0.1 rad that init.pitch is validated against.
  double small_angle_limit_rad = 0.1;
};

struct Classification {
  MotionClass motion = MotionClass::unsettled;
  int period = 0;             // P: impacts (and chatter-to-stick events) in the repeating pattern
  std::int64_t cycles = 0;    // K: drive periods the pattern spans
  int points = 0;             // section points in the pattern (impacts, sticks and lift-offs)
  // Periodic: a foot sticks on the orbit (the pattern has a stick event, a chatter tail
  // or a landing at zero rate: the body rides the floor part of every cycle), else the
  // orbit is pure flight and impacts. A compliant contact is an indentation, reported as
  // onset and release, never as sticking: false there.
  bool sticks = false;
  // Periodic: the gait repeats too, i.e. the body's surge velocity X' at the pattern's
  // section events repeats with it (to the velocity tolerance, on the larger of the
  // vertical and surge velocity scales). The class is the vertical motion's (model.md
  // s.5); with friction X' can drift while the vertical motion repeats (feet sliding
  // against each other leave X' neutral), and that is a periodic class with a gait that
  // does not repeat. Always true without friction (X' constant).
  bool gait_repeats = false;
  // Periodic, named by what does not depend on the solver: the sticks in the pattern (a
  // chatter run summed to its stick counts as one stick with it) and the impacts between
  // them that are resolved, i.e. not part of the chatter run a stick ends (the maximal run
  // of impacts of the sticking foot just before it, each slower than the one before). A
  // complete chatter has infinitely many impacts, P counts those the solver resolved
  // before summing the tail; these two do not change with its tolerance.
  int sticks_per_pattern = 0;
  int resolved_impacts = 0;
  UnsettledReason unsettled = UnsettledReason::none;  // why, when motion is unsettled
  ClassifyOptions options;    // the tolerances used, for the output
};

// `points` is the kept (post-transient) section; `resting` says the run ended with the
// body at rest on the floor for good; `complete` that the run kept every point it was
// asked for (otherwise a bound stopped it first and no repeat means `unsettled`).
Classification classify(const std::vector<SectionPoint>& points, bool resting, bool complete,
                        const ClassifyOptions& options = {});

// The class of a motion classify() found aperiodic, from its largest Lyapunov exponent
// per section point and that estimate's standard error (NaN error: treated as 0; NaN
// exponent: stays aperiodic). See MotionClass for the rule.
MotionClass split_aperiodic(double lyapunov, double error, const ClassifyOptions& options = {});
// The same split on a classification: an unsettled result says why (contracting or
// superstable). A classification that is not aperiodic is returned as it is.
Classification split_aperiodic(const Classification& aperiodic, double lyapunov, double error);

// The class of a run given the classification of its equations' motion and the largest
// |theta| over the WHOLE run, transient included (once the small-angle model is left,
// what follows is not a crawler's motion either): `equations` itself, unless the body
// pitches (`pitch`) and that largest |theta| exceeds equations.options.
// small_angle_limit_rad; then out_of_model with P = K = 0 (what the equations did stays
// in `equations`). Heave-only runs are never out_of_model.
Classification small_angle_class(const Classification& equations, bool pitch, double max_pitch_run_rad);

}  // namespace gallop
