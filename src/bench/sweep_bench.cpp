#include "gallop/bench/sweep_bench.hpp"

#include <chrono>
#include <string>

namespace gallop {

Study speedup_study() {
  // 128 points of a few thousand impacts each: per-point work in milliseconds.
  static const char* text = R"(
axes = [ {key = "table.gamma", from = 1.5, to = 5.5, steps = 16},
         {key = "contact.restitution", from = 0.3, to = 0.86, steps = 8} ]
[fixed]
model.kind = "table"
table.frequency = 30e3
init.height = 1e-7
[run]
transient = 2000
impacts = 2000
)";
  return parse_study(text, "<sweep benchmark>");
}

SweepSpeedup measure_sweep_speedup(const Study& study, int threads, const PointEvaluator& evaluate) {
  using clock = std::chrono::steady_clock;
  std::string sink;
  auto write = [&sink](std::string_view rows) {
    sink.append(rows);
    if (sink.size() > (1u << 16)) sink.clear();
  };
  auto time_run = [&](int n, std::int64_t first) {
    SweepOptions o;
    o.threads = n;
    o.first = first;
    o.evaluate = evaluate;
    auto t0 = clock::now();
    run_sweep(study, o, write);
    return std::chrono::duration<double>(clock::now() - t0).count();
  };
  SweepSpeedup s;
  s.threads = threads;
  s.points = study.points;
  // Warm-up: thread pool start, first-touch allocations (the last few points only).
  time_run(threads, std::max<std::int64_t>(0, study.points - 2 * threads));
  s.seconds_1 = time_run(1, 0);
  s.seconds_n = time_run(threads, 0);
  s.speedup = s.seconds_n > 0 ? s.seconds_1 / s.seconds_n : 0;
  return s;
}

}  // namespace gallop
