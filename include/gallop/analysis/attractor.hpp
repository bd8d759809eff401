#pragma once
// Attractor identity (model.md s.8): a name for the motion a settled run ends on that
// does not depend on the state it was entered from, so that runs released from
// different states can be grouped by the attractor they reach.
//
//   periodic       P, K, the section events in the pattern (whether a foot sticks on
//                  the orbit among them) and the pattern itself up to a cyclic shift:
//                  two runs on one orbit enter it at different points of the pattern.
//                  Matched when some cyclic shift puts every event on the other's
//                  (same foot and kind, phase within phase_tolerance, velocity within
//                  velocity_tolerance of the larger speed): the classifier's own
//                  tolerances loosened by 100, since each run is only within them of its
//                  own repetition, not of the exact orbit.
//   resting        one attractor (the body at rest on its feet).
//   chaotic, quasiperiodic, aperiodic
//                  the class and where the kept section lives on the impact map: an
//                  occupancy histogram over (foot, phase, impact speed) cells, speeds in
//                  units of the system's speed scale. Matched when the histograms
//                  overlap (sum of the smaller share of each cell) by at least `overlap`.
//                  Coarse on purpose: two samples of one chaotic set must match, so this
//                  cannot tell apart two chaotic sets that share their cells.
//   unsettled, out_of_model
//                  not attractors of the model (a run that did not settle, a motion
//                  beyond the small-angle equations): each class is one group, reported
//                  as such.
// Grouping is first-match in the order the signatures are given (group_attractors):
// deterministic, whatever computed them.
#include <cstdint>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/analysis/section_point.hpp"

namespace gallop {

struct AttractorOptions {
  double phase_tolerance = 1e-4;     // rad
  double velocity_tolerance = 1e-4;  // relative to the larger |velocity| of the two patterns
  int phase_cells = 12;              // occupancy cells over [0, 2 pi)
  int speed_cells = 4;               // ... over impact speeds [0, max_speed) speed scales (the last open)
  double max_speed = 4;
  double overlap = 0.5;
};

struct AttractorSignature {
  MotionClass motion = MotionClass::unsettled;
  int period = 0;             // P
  std::int64_t cycles = 0;    // K
  bool sticks = false;
  // Periodic: its name by what does not depend on the solver (Classification).
  int sticks_per_pattern = 0;
  int resolved_impacts = 0;
  std::vector<SectionPoint> pattern;  // periodic: the repeating section events, in order
  std::vector<double> occupancy;      // chaotic, quasiperiodic, aperiodic: cell shares (sum 1)
};

// The signature of a run classified `c` whose kept section is `section` (its last
// c.points events are the pattern of a periodic run); `speed_scale` (m/s) sets the
// occupancy's speed cells (ContactSystem::speed_scale()).
AttractorSignature attractor_signature(const Classification& c, const std::vector<SectionPoint>& section,
                                       double speed_scale, const AttractorOptions& options = {});

bool same_attractor(const AttractorSignature& a, const AttractorSignature& b, const AttractorOptions& options = {});

// How far apart two attractors are when one follows the other over a parameter (basin
// continuation: the section points move with it, so same_attractor's tolerance would
// lose them): infinity unless they are of one kind (class; for periodic orbits also P,
// K, sticks and the feet and kinds of the pattern up to a cyclic shift; orbits that
// stick follow whatever their P, the chatter impacts before the stick being counted in
// it), else the largest phase difference (rad) plus relative velocity difference at the
// best cyclic shift (periodic; sticking: the phase differences of the stick and
// lift-off), 1 - the occupancies' overlap (chaotic, quasiperiodic, aperiodic),
// or 0 (the other classes).
double attractor_distance(const AttractorSignature& a, const AttractorSignature& b);

// Branch ids of `current` attractors following `previous` ones (their branch ids in
// `previous_branch`): greedily by increasing distance, each previous attractor continued
// by at most one current one; the others get new ids from `next_branch` (incremented).
std::vector<int> follow_attractors(const std::vector<AttractorSignature>& previous, const std::vector<int>& previous_branch,
                                   const std::vector<AttractorSignature>& current, int& next_branch);

// The attractor of every signature: ids 0, 1, ... in order of first appearance, each
// signature matched against the first signature (the representative) of every earlier
// group in id order.
std::vector<int> group_attractors(const std::vector<AttractorSignature>& signatures,
                                  const AttractorOptions& options = {});

}  // namespace gallop
