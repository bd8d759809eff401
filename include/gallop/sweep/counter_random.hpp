#pragma once
// Counter-based random numbers: SplitMix64 (Steele, Lea and Flood 2014) of seed +
// golden-ratio x counter, uniform in [0, 1). The same (seed, counter) gives the same
// number on every thread and shard, which keeps censuses and tolerance designs
// deterministic whatever the split.
#include <cstdint>

namespace gallop {

inline double counter_uniform(std::uint64_t seed, std::uint64_t counter) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * counter;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

}  // namespace gallop
