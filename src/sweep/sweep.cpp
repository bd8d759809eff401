#include "gallop/sweep/sweep.hpp"

#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <exception>

#include "gallop/design/errors.hpp"

namespace gallop {

int sweep_threads(int threads) {
  return threads > 0 ? threads : std::max(1, tbb::info::default_concurrency());
}

namespace {

// A run of consecutive shard ordinals: the unit of parallel work and of writing.
struct Chunk {
  std::int64_t first = 0;  // shard ordinal
  std::int64_t count = 0;
  std::string rows;
  std::int64_t failed = 0;
  std::int64_t first_failed = -1;
  std::string failure;
  bool cancelled = false;  // stopped before its last point: not written
};

}  // namespace

SweepOutcome run_sweep(const Study& study, const SweepOptions& options, const SweepWriter& write) {
  const int threads = sweep_threads(options.threads);
  const std::int64_t size = shard_size(study.points, options.shard);
  SweepOutcome outcome;
  outcome.done = std::clamp<std::int64_t>(options.first, 0, size);
  const std::int64_t resumed = outcome.done;
  if (outcome.done >= size) {
    outcome.complete = true;
    return outcome;
  }
  const PointEvaluator evaluate = options.evaluate ? options.evaluate : PointEvaluator(evaluate_point);
  RunOptions run = study.run;  // every point's simulations read the stop flag
  run.simulate.cancel = options.stop;
  const auto stopping = [&options] { return options.stop && options.stop->load(std::memory_order_relaxed); };
  // Chunks: small when points are few (balance, prompt stop), up to 64 points when they
  // are many (amortise the pipeline's per-token cost over tiny points).
  const std::int64_t remaining = size - outcome.done;
  const std::int64_t chunk = std::clamp<std::int64_t>(remaining / (256 * threads), 1, 64);
  // Tokens in flight bound the reorder buffer: at most this many chunks exist at once.
  const std::size_t tokens = static_cast<std::size_t>(4 * threads);
  std::int64_t next = outcome.done;

  auto source = [&](tbb::flow_control& fc) -> Chunk {
    if (next >= size || stopping()) {
      fc.stop();
      return {};
    }
    Chunk c;
    c.first = next;
    c.count = std::min(chunk, size - next);
    next += c.count;
    return c;
  };
  auto work = [&](Chunk c) -> Chunk {
    Design design;  // this task's workspace
    c.rows.reserve(static_cast<std::size_t>(c.count) * 192);
    for (std::int64_t j = 0; j < c.count; ++j) {
      const std::int64_t index = shard_point(options.shard, c.first + j);
      PointResult result;
      std::string failure;
      c.cancelled = stopping();
      try {
        if (!c.cancelled) {
          point_design(study, index, design);
          result = evaluate(design, run);
        }
      } catch (const Cancelled&) {
        c.cancelled = true;
      } catch (const std::exception& e) {
        failure = e.what();
      } catch (...) {
        failure = "unknown error";
      }
      if (c.cancelled) break;  // the chunk is not written: a resume computes it
      if (!failure.empty()) {
        result = PointResult{};
        result.failed = true;
        if (c.failed++ == 0) {
          c.first_failed = index;
          c.failure = std::move(failure);
        }
      }
      append_csv_row(c.rows, study, index, result);
    }
    return c;
  };
  bool cut = false;  // a chunk was cancelled: it and every later one stay unwritten
  auto sink = [&](Chunk c) {
    cut = cut || c.cancelled;
    if (cut) return;
    write(c.rows);
    outcome.done += c.count;
    if (c.failed && outcome.failed == 0) {
      outcome.first_failed = c.first_failed;
      outcome.first_failure = std::move(c.failure);
    }
    outcome.failed += c.failed;
    if (options.progress) options.progress(SweepProgress{outcome.done, size, resumed});
  };

  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_pipeline(tokens, tbb::make_filter<void, Chunk>(tbb::filter_mode::serial_in_order, source) &
                                       tbb::make_filter<Chunk, Chunk>(tbb::filter_mode::parallel, work) &
                                       tbb::make_filter<Chunk, void>(tbb::filter_mode::serial_in_order, sink));
  });
  outcome.complete = outcome.done >= size;
  return outcome;
}

}  // namespace gallop
