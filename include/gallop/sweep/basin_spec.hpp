#pragma once
// What a basin census runs (basins.hpp): the release states, a grid over some of the
// release-state keys or uniform random samples in a box over them, and how attractors
// are told apart. Its own header so that a study's run options can hold one.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/analysis/attractor.hpp"

namespace gallop {

// The keys a census varies.
bool is_release_key(std::string_view key);
const std::vector<std::string>& release_keys();

struct ReleaseAxis {
  std::string key;
  double from = 0, to = 0;
  std::int64_t count = 1;  // grid: values from, ..., to evenly (1: from alone); random: unused
  // A grid of init.phase over one whole period (to = from + 2 pi): the drive phase is
  // periodic, so its N values are from + 2 pi k / N, k < N (the end is the start again).
  bool periodic() const;
};

struct BasinSpec {
  std::vector<ReleaseAxis> axes;  // a grid (the first axis varies slowest), or the random box
  bool random = false;
  std::int64_t samples = 0;       // random: states drawn uniformly in the box
  std::uint64_t seed = 0;
  AttractorOptions attractor;
};

}  // namespace gallop
