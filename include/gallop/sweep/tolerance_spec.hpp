#pragma once
// A study's [tolerance] table: design keys with +/- deltas (a manufacturing or material
// tolerance) and which perturbed designs every grid point also runs, the same
// perturbations at every point. Its own header so that a study's run options can hold one.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/design/design.hpp"

namespace gallop {

struct ToleranceKey {
  std::string key;   // a real-valued design key or a list element (feet.positions[0])
  double delta = 0;  // > 0, the key's unit: the key ranges over its point's value +/- delta
};

// Which perturbed designs a point runs (k keys):
//   one_at_a_time  2k: each key alone at +delta and at -delta (the default: linear in k,
//                  and it says which key's tolerance moves the result)
//   corners        2^k: every key at +delta or -delta (the extremes of a response that is
//                  monotone in each key lie there)
//   random         `samples` designs uniform in the box (SplitMix64 from seed, design, key)
enum class ToleranceDesigns : std::uint8_t { one_at_a_time, corners, random };
const char* to_string(ToleranceDesigns d);

struct ToleranceSpec {
  std::vector<ToleranceKey> keys;  // in the order written; empty: no [tolerance]
  ToleranceDesigns designs = ToleranceDesigns::one_at_a_time;
  std::int64_t samples = 0;  // random
  std::uint64_t seed = 1;    // random
  bool active() const { return !keys.empty(); }
};

inline constexpr std::size_t max_tolerance_keys = 64;     // the random designs' streams are 64 keys apart
inline constexpr std::size_t max_corner_keys = 12;        // 4096 designs
inline constexpr std::int64_t max_tolerance_samples = 100'000;

// Perturbed designs per point: 2k, 2^k or samples.
std::int64_t tolerance_designs(const ToleranceSpec& spec);

// Design j's offset of each key as a multiple of its delta, in [-1, 1]: one at a time key
// j / 2 at +1 (j even) or -1 and the others 0; corners bit k of j set: +1, else -1;
// random uniform in [-1, 1). The same at every point, on any thread.
std::vector<double> tolerance_offsets(const ToleranceSpec& spec, std::int64_t j);

// `nominal` with each key at its value + offset * delta (set_key of the shortest decimal
// of the sum). Throws InputError from get_key or set_key.
void perturbed_design(const Design& nominal, const ToleranceSpec& spec, std::int64_t j, Design& out);

// Why `key` cannot carry a tolerance on `design` ("" when it can): not a design key, a
// whole list (feet.positions: give each element), a value that is not a real number
// (text, a flag, an unset key, a whole-number key such as drive.mode), or a key with no
// effect here (key_without_effect; `deciding_axes` holds keys a study varies, which keep it).
std::string tolerance_key_problem(const Design& design, std::string_view key,
                                  const std::vector<std::string>& deciding_axes);

}  // namespace gallop
