#pragma once
// Running a study: every point of a shard evaluated on oneTBB worker threads, the rows
// handed to a writer strictly in grid order. Memory stays flat however large the grid:
// points are generated from their index, a bounded number of chunks is in flight, and
// every workspace (design, engine state) lives only as long as its point.
//
// Determinism: a row depends only on its point's design and the run options, never on
// the thread count, the chunking or the shard split, so the output is byte-identical
// for any --threads and for any shard split merged back.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep_csv.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

struct SweepProgress {
  std::int64_t done = 0;     // shard points written so far (including resumed ones)
  std::int64_t total = 0;    // shard points
  std::int64_t resumed = 0;  // points that were already written when this run started
};

// How one point is evaluated; the default is evaluate_point. Must be thread-safe and
// deterministic; it may throw Cancelled once run.simulate.cancel is set (the point is
// then not written).
using PointEvaluator = std::function<PointResult(const Design&, const RunOptions&)>;

struct SweepOptions {
  int threads = 0;               // worker threads (0: every core the process may use)
  Shard shard;                   // which points (1/1: all)
  std::int64_t first = 0;        // shard ordinal to start at (a resume)
  // Set asynchronously (a signal handler) to stop: no new point starts, the points
  // running are abandoned within a fraction of a second (their simulations read it as
  // SimulateOptions::cancel), the rows before the first unfinished one are written in
  // order, then run_sweep returns (complete false; a resume computes the rest).
  const std::atomic<bool>* stop = nullptr;
  // Called on the writer thread after each chunk of rows is written.
  std::function<void(const SweepProgress&)> progress;
  PointEvaluator evaluate;       // empty: evaluate_point
};

// Receives CSV rows (whole lines, in grid order) on one thread at a time.
using SweepWriter = std::function<void(std::string_view rows)>;

struct SweepOutcome {
  std::int64_t done = 0;          // shard ordinal reached (rows now written, including resumed)
  bool complete = false;          // every point of the shard is written
  std::int64_t failed = 0;        // points this run whose evaluation threw (class `failed`)
  std::int64_t first_failed = -1; // grid index of the first of them
  std::string first_failure;      // and its message
};

// Worker threads a sweep uses for `threads` (0: all cores available to the process).
int sweep_threads(int threads);

// Evaluate shard points options.first.. and write their rows (not the preamble: see
// csv_preamble). Exceptions of the writer propagate (and stop the sweep); exceptions
// of a point's evaluation make it a `failed` row.
SweepOutcome run_sweep(const Study& study, const SweepOptions& options, const SweepWriter& write);

}  // namespace gallop
