#pragma once
// A set of feet as a bit mask (bit i: foot i): the engines' contact, stuck and slip sets.
namespace gallop {

inline constexpr bool has(unsigned mask, int foot) { return (mask >> foot) & 1u; }

}  // namespace gallop
