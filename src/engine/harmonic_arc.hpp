#pragma once
// Internal to the rigid engine and its friction: the sign structure over the drive phase
// of h(Phi) = c0 + s sin Phi + c cos Phi (a stuck foot's normal force, a friction cone's
// margin). Where it is negative is an arc of the cycle, the same every period. Negative
// arcs narrower than 2 arc_min are tangencies (h touches zero) and count as never
// negative; positive arcs that narrow as always negative. At both ends of the negative
// arc a phase tolerance eps decides: within eps before its start h counts as
// non-positive (about to lose its sign), within eps before its end as positive. These
// two zones partition the cycle, so of two complementary decisions (stick or fly, grip
// or slide) exactly one is admissible at any phase.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace gallop::detail {

inline double wrap_phase(double x) {
  constexpr double two_pi = 2 * std::numbers::pi;
  x = std::fmod(x, two_pi);
  if (x < 0) x += two_pi;
  if (x >= two_pi) x -= two_pi;
  return x;
}

struct Arc {
  enum Kind : unsigned char { normal, never, always };
  Kind kind = never;
  double start = 0;  // Phi where the negative arc opens
  double width = 0;  // its length, 2 D
};

inline Arc make_arc(double c0, double s, double c, double arc_min) {
  constexpr double pi = std::numbers::pi;
  Arc a;
  double R = std::hypot(s, c);
  if (!(R > 0)) {
    a.kind = c0 > 0 ? Arc::never : Arc::always;
    return a;
  }
  double ratio = c0 / R;
  if (ratio >= 1) return a;
  if (ratio <= -1) {
    a.kind = Arc::always;
    return a;
  }
  double D = std::acos(ratio);
  if (D < arc_min) return a;
  if (D > pi - arc_min) {
    a.kind = Arc::always;
    return a;
  }
  // h = c0 + R sin(Phi + phi), negative for Phi + phi in (3 pi/2 - D, 3 pi/2 + D).
  a.kind = Arc::normal;
  a.start = wrap_phase(1.5 * pi - D - std::atan2(c, s));
  a.width = 2 * D;
  return a;
}
// make_arc remembered for the last four harmonics asked for on this thread (the same
// bits: a pure function of its arguments). A persistent contact asks for the same
// friction cone at every stick-slip event, and each costs an acos, an atan2 and a hypot.
inline Arc make_arc_remembered(double c0, double s, double c, double arc_min) {
  // keyed on the bits (the sign of a zero changes atan2)
  struct Entry {
    bool used = false;
    std::uint64_t key[4] = {};
    Arc arc;
  };
  thread_local Entry cache[4];
  thread_local int next = 0;
  const std::uint64_t key[4] = {std::bit_cast<std::uint64_t>(c0), std::bit_cast<std::uint64_t>(s),
                                std::bit_cast<std::uint64_t>(c), std::bit_cast<std::uint64_t>(arc_min)};
  for (const Entry& e : cache)
    if (e.used && e.key[0] == key[0] && e.key[1] == key[1] && e.key[2] == key[2] && e.key[3] == key[3]) return e.arc;
  const Arc a = make_arc(c0, s, c, arc_min);
  cache[next] = Entry{true, {key[0], key[1], key[2], key[3]}, a};
  next = (next + 1) & 3;
  return a;
}
// h <= 0 now, or about to be.
inline bool nonpos_now(const Arc& a, double Phi, double eps) {
  constexpr double two_pi = 2 * std::numbers::pi;
  if (a.kind != Arc::normal) return a.kind == Arc::always;
  double p = wrap_phase(Phi - a.start);
  return p >= two_pi - eps || p < a.width - eps;
}
// Time until h is non-positive (0 when nonpos_now).
inline double time_to_nonpos(const Arc& a, double Phi, double eps, double w) {
  constexpr double two_pi = 2 * std::numbers::pi;
  if (a.kind == Arc::never) return std::numeric_limits<double>::infinity();
  if (a.kind == Arc::always) return 0;
  double p = wrap_phase(Phi - a.start);
  if (p >= two_pi - eps || p < a.width - eps) return 0;
  return (two_pi - p) / w;
}
// Time until h is positive again (0 unless nonpos_now).
inline double time_to_positive(const Arc& a, double Phi, double eps, double w) {
  constexpr double two_pi = 2 * std::numbers::pi;
  if (a.kind == Arc::never) return 0;
  if (a.kind == Arc::always) return std::numeric_limits<double>::infinity();
  double p = wrap_phase(Phi - a.start);
  if (p >= two_pi - eps) return (two_pi - p + a.width - eps) / w;
  if (p < a.width - eps) return (a.width - eps - p) / w;
  return 0;
}

}  // namespace gallop::detail
