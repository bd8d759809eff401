#pragma once
// Tangent vectors an engine carries through its own integration (the compliant engine,
// whose flow between events is not closed form; the rigid engine's linearisation is a
// separate model instead, tangent_map.hpp). Each column is a fixed-time perturbation of
// the body state, as in tangent_map.hpp,
//
//     x = (Y, Y', theta, theta')   (heave + pitch)      x = (Y, Y')   (heave-only),
//
// together with, per foot, the perturbation of the approach speed v0 its current
// contact is damped with: the Hertz law's v0 is the gap rate at the contact's onset,
// so while the foot indents the floor it is part of the hybrid state, and a
// perturbation of the state at the onset carries on through it. The engine sets a
// foot's row at its onset and clears it at its release (0 while the foot is free, and
// 0 for a contact that started indenting before the run: v0 counts as given there).
// The norm, the renormalisation and the exponents are the observer's (lyapunov.hpp):
// the engine only maps the columns forward, in place.
#include <Eigen/Dense>

#include "gallop/engine/event.hpp"
#include "gallop/engine/tangent_map.hpp"

namespace gallop {

struct CarriedTangent {
  TangentMatrix body;  // dim x columns, SI units (m, m/s, rad, rad/s per unit perturbation)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, 4> approach;  // feet x columns, m/s
  // The rigid engine with coupled friction (heave + pitch): the perturbation of X', which
  // the slip and so the friction forces depend on; like the approach speeds, carried
  // with the columns but not part of their norm (zero and unused elsewhere).
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 4> surge;
  // The compliant engine with the Mindlin spring: each foot's elastic tangential
  // displacement (m), carried the same way (its force turns the body with pitch).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_feet, 4> spring;
  // False once the engine skipped time it could not carry the columns through (the
  // compliant engine's skip of a steady state's whole periods): they mean nothing after.
  bool valid = true;

  // `columns` tangent vectors of a body of dimension `dim` with `feet` feet, all zero.
  CarriedTangent(int dim, int feet, int columns)
      : body(TangentMatrix::Zero(dim, columns)),
        approach(decltype(approach)::Zero(feet, columns)),
        surge(decltype(surge)::Zero(1, columns)),
        spring(decltype(spring)::Zero(feet, columns)) {}
  CarriedTangent() = default;
};

}  // namespace gallop
