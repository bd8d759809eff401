#pragma once
// What the beam layer hands the contact engines: how each foot moves, and the
// rigid body the feet carry. Everything is steady-state at one drive frequency.
#include <vector>

namespace gallop {

struct FootMotion {
  double x_m = 0;                 // position along the stator from its end
  double lever_m = 0;             // x - x_G, the pitch lever arm
  // Vertical motion of the foot relative to the rigid body: u(t) = amplitude sin(omega t + phase).
  double amplitude_m = 0;
  double phase_rad = 0;
  // Horizontal motion of the foot's tip relative to the rigid body, along +x (model.md
  // s.7: the tip at depth c = h/2 + feet.height moves by c w'; FE: plus the axial
  // displacement): w(t) = amp sin(omega t + phase).
  double tangential_amplitude_m = 0;
  double tangential_phase_rad = 0;
  // Depth of the foot's tip below the body's centre of mass (its lever for the moment of
  // a tangential force, model.md s.7): the centre's height above the stator's bottom
  // face plus feet.height. 0 for the table (no pitch).
  double depth_m = 0;
  double gamma = 0;               // amplitude * omega^2 / g
};

struct RigidBody {
  double mass_kg = 0;
  double com_x_m = 0;             // centre of mass along the stator
  double pitch_inertia_kgm2 = 0;  // about the centre of mass
};

struct Plant {
  double omega_rad_s = 0;         // drive angular frequency
  double gravity = 9.80665;
  RigidBody body;
  std::vector<FootMotion> feet;   // one (table limit) or two (crawler)
};

}  // namespace gallop
