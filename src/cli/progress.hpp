#pragma once
// Signs of life on standard error for long commands (sweep, orbit). On a terminal: one
// line rewritten in place a few times a second. Elsewhere (nohup, Slurm, a pipe): one
// line every GALLOP_PROGRESS_INTERVAL seconds (default 10), so a log shows the run is
// alive, how far it is and when it will end. `quiet` silences both.
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace gallop::cli {

// GALLOP_PROGRESS_INTERVAL (seconds, a positive number) or 10; throws InputError
// naming the variable when it is set to anything else.
double progress_interval_seconds();

// "H:MM:SS", or "--:--:--" when unknown.
std::string clock_text(double seconds);

class Progress {
 public:
  // `command` names the lines ("sweep"), `unit` what is counted ("points").
  Progress(std::string command, std::string unit, bool quiet);
  // `done` of `total` (`resumed` of them were done before this run: not in the rate);
  // `note` is appended on a terminal only (it changes too often for a log).
  void update(std::int64_t done, std::int64_t total, std::int64_t resumed = 0, std::string_view note = {});
  // Ends a terminal line (before other messages).
  void clear();
  double elapsed() const;
  bool quiet() const { return quiet_; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_, unit_;
  bool quiet_, tty_;
  double interval_;
  bool shown_ = false;
  Clock::time_point start_ = Clock::now(), last_{};
};

// Counts the class field (field `class_field`, from 0) of every row of sweep CSV text
// (lines that start with a digit: the `#` lines and the header are skipped); with a
// `reason_field`, unsettled rows are also counted as "unsettled:REASON"; with an
// `outside_field`, rows whose rigid_outside is true as outside_validity_count.
inline constexpr std::string_view outside_validity_count = "validity:outside";
void count_classes(std::string_view csv_text, int class_field, std::map<std::string, std::int64_t>& counts,
                   int reason_field = -1, int outside_field = -1);

// The closing lines of a sweep: how many points, in what wall time, each class's share,
// and for unsettled points what to raise. Each line ends in '\n'.
std::string sweep_summary(const std::map<std::string, std::int64_t>& counts, std::int64_t computed, double seconds,
                          int threads);

}  // namespace gallop::cli
