#pragma once
// Tangent vectors of the compliant engine (docs/compliant_engine.md, "Tangent vectors"),
// dimensionless like the state: rows y, y', p, p', then each foot's approach speed w,
// with the Mindlin spring X' and each foot's spring displacement delta; a column per
// vector. Integrated along the dense output, one Runge-Kutta step of order 6 per
// integration step, so the events are the same with or without them.
#include <Eigen/Dense>

#include "gallop/engine/carried_tangent.hpp"
#include "gallop/engine/event.hpp"
#include "rhs.hpp"

namespace gallop::compliant {

// Row-major: the variational equations act on rows, all four columns at once (columns
// beyond those carried are zero and stay so).
using Tangent = Eigen::Matrix<double, 5 + 2 * max_feet, 4, Eigen::RowMajor>;
constexpr int iW(int i) { return 4 + i; }
inline constexpr int iTU = 4 + max_feet;               // X'
constexpr int iTD(int i) { return 5 + max_feet + i; }  // delta_i

// The Hertz forces' derivatives at (x, t): df_i = -a_i (dy + l_i dp) - b_i (dy' + l_i dp') + c_i dw_i.
struct ForceGradient {
  double a[max_feet] = {}, b[max_feet] = {}, c[max_feet] = {};
};

ForceGradient force_gradient(const K& k, const Segment& s, const Vec& x, double sn, double cs);

// One classical Runge-Kutta step of h of X' = A(t) X (the variational equations of Rhs,
// the approach speeds constant), A(t) given at the start, the midpoint and the end.
void tangent_rk4(const K& k, const Segment& s, Tangent& X, int columns, double h, const ForceGradient& ga,
                 const ForceGradient& gm, const ForceGradient& gb);
// Butcher's seven-stage Runge-Kutta method of order 6 over h (his 1964 one: nodes 0,
// 1/3, 2/3, 1/3, 1/2, 1/2, 1), A(t) at 0, h/3, 2h/3, h/2 and h: one step of it a whole
// integration step, on the states at its certified fit's nodes (1/3, 2/3).
void tangent_rk6(const K& k, const Segment& s, Tangent& X, int columns, double h, const ForceGradient& g0,
                 const ForceGradient& g13, const ForceGradient& g23, const ForceGradient& g12, const ForceGradient& g1);
// Whether the Hertz forces' gradient is smooth over a step of h from x0 to x1 (sn, cs:
// sin and cos of its ends), as tangent_rk6's order needs: every indenting foot at least
// two steps' worth of its indentation rate from d = 0 at both ends. Near an onset or a
// release the gradient goes as d^(1/2), which a single step of high order resolves worse
// than pieces of RK4.
bool smooth_over(const K& k, const Segment& s, const Vec& x0, double sn0, double cs0, const Vec& x1, double sn1,
                 double cs1, double h);

// The caller's CarriedTangent while one advance() carries it, dimensionless (SI units
// per unit of the state's components: body_unit).
struct TangentCarry {
  bool carry = false;  // false: none given, or invalid (then nothing is carried)
  int columns = 0;
  int feet = 0;
  int body_rows = 2;
  bool mindlin = false;  // X' and the springs are carried too
  double body_unit[4] = {};
  double w_unit = 1;
  Tangent X = Tangent::Zero();

  TangentCarry(const K& k, const CarriedTangent* tangent);
  // Flight for local time t (closed form: y += t y', p += t p').
  void flight(double t);
  // The saltation at foot's event of `kind` at local time t, state xe (sn, cs: sin t,
  // cos t), the contact set `seg` as before the event.
  void saltation(const K& k, const Segment& seg, EventKind kind, int foot, const Vec& xe, double sn, double cs);
  // Mindlin: foot's spring starts holding at the cone's edge, delta = sigma mu N / k_t
  // (the vector field is continuous there, so only delta's row is set: sigma mu dN / k_t,
  // or, where the hold comes as the force leaves its clamp at 0, -s dt*). gap_accel: the
  // foot's gap acceleration there (y'' + r p'' - u'').
  void hold_at_cone(const K& k, const Segment& seg, int foot, std::int8_t sigma, const Vec& x, double sn, double cs,
                    double gap_accel);
  // Write the columns back to `tangent` (SI units), if carried.
  void store(CarriedTangent& tangent) const;
};

}  // namespace gallop::compliant
