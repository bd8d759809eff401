#pragma once
// The sweep benchmark: the same small study timed on 1 thread and on N threads in one
// process (`gallop bench` reports it as sweep_speedup_2_threads).
#include <cstdint>

#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep.hpp"

namespace gallop {

struct SweepSpeedup {
  int threads = 2;
  std::int64_t points = 0;
  double seconds_1 = 0;  // wall time on one thread
  double seconds_n = 0;  // wall time on `threads` threads
  double speedup = 0;    // seconds_1 / seconds_n
};

// A small map (bouncing-ball table limit, Gamma x restitution) whose points each cost
// milliseconds, so per-point work dominates scheduling and writing.
Study speedup_study();

// Times `study` (rows formatted and discarded) on 1 and on `threads` threads, after a
// short warm-up; `evaluate` empty = evaluate_point.
SweepSpeedup measure_sweep_speedup(const Study& study, int threads = 2, const PointEvaluator& evaluate = {});

}  // namespace gallop
