#pragma once
// The body the feet carry: stator plus patch as two rigid rectangular blocks
// (feet massless). Mass, centre of mass and pitch inertia about the centre of mass.
#include "gallop/design/design.hpp"
#include "gallop/beam/plant.hpp"

namespace gallop {

// Mass properties of the stator (x in [0, L], height 0..h) and the patch on top
// (x in [patch_start, patch_start + L_p], height h..h + h_p), per unit of nothing: SI.
struct MassProperties {
  RigidBody body;          // mass, x_G, pitch inertia about G (axis along the width)
  double com_height_m = 0;  // z_G above the stator's bottom face (enters the inertia)
};

// Each block contributes m (l^2 + t^2)/12 about its own centroid plus m d^2 for the
// offset d of its centroid from G in both x and z (parallel-axis theorem).
MassProperties mass_properties(const Design& design);

// Convenience: just the RigidBody the plant needs.
inline RigidBody rigid_body(const Design& design) { return mass_properties(design).body; }

}  // namespace gallop
