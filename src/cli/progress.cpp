#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "gallop/analysis/validity.hpp"
#include "gallop/design/errors.hpp"

namespace gallop::cli {

double progress_interval_seconds() {
  const char* text = std::getenv("GALLOP_PROGRESS_INTERVAL");
  if (!text || !*text) return 10.0;
  char* end = nullptr;
  const double s = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(s > 0) || !std::isfinite(s))
    throw InputError(std::string("GALLOP_PROGRESS_INTERVAL=") + text, "must be a positive number of seconds");
  return s;
}

std::string clock_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "--:--:--";
  long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

Progress::Progress(std::string command, std::string unit, bool quiet)
    : command_(std::move(command)),
      unit_(std::move(unit)),
      quiet_(quiet),
      tty_(isatty(STDERR_FILENO) != 0),
      interval_(progress_interval_seconds()),
      last_(Clock::now()) {}

void Progress::update(std::int64_t done, std::int64_t total, std::int64_t resumed, std::string_view note) {
  if (quiet_) return;
  const auto now = Clock::now();
  const bool last = done >= total;
  if (tty_) {
    if (!last && now - last_ < std::chrono::milliseconds(200)) return;
  } else {
    if (last || now - last_ < std::chrono::duration<double>(interval_)) return;  // the summary says the end
  }
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done - resumed) / elapsed : 0;
  const double left = rate > 0 ? static_cast<double>(total - done) / rate : -1;
  const double percent = total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
  char line[256];
  std::snprintf(line, sizeof line, "%s: %lld / %lld %s (%.1f%%)  %.3g %s/s  %s left", command_.c_str(),
                static_cast<long long>(done), static_cast<long long>(total), unit_.c_str(), percent, rate,
                unit_.c_str(), clock_text(left).c_str());
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s%.*s", line, note.empty() ? "" : "  ", static_cast<int>(note.size()), note.data());
    shown_ = true;
  } else {
    std::fprintf(stderr, "gallop %s, %s elapsed\n", line, clock_text(elapsed).c_str());
  }
  std::fflush(stderr);
}

void Progress::clear() {
  if (shown_) std::fprintf(stderr, "\r\033[K");
  shown_ = false;
}

double Progress::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

void count_classes(std::string_view text, int class_field, std::map<std::string, std::int64_t>& counts,
                   int reason_field, int outside_field) {
  const int last = std::max({class_field, reason_field, outside_field});
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    if (line.empty() || line[0] < '0' || line[0] > '9') continue;
    int field = 0;
    bool quoted = false, unsettled = false;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= line.size() && field <= last; ++i) {
      const bool sep = i == line.size() || (line[i] == ',' && !quoted);
      if (i < line.size() && line[i] == '"') quoted = !quoted;
      if (!sep) continue;
      const std::string_view value = line.substr(start, i - start);
      if (field == class_field) {
        ++counts[std::string(value)];
        unsettled = value == "unsettled";
      } else if (field == reason_field && unsettled) {
        ++counts["unsettled:" + std::string(value)];
      } else if (field == outside_field && value == "true") {
        ++counts[std::string(outside_validity_count)];
      }
      ++field;
      start = i + 1;
    }
  }
}

std::string sweep_summary(const std::map<std::string, std::int64_t>& counts, std::int64_t computed, double seconds,
                          int threads) {
  // Classes; "unsettled:REASON" keys break the unsettled ones down.
  std::int64_t total = 0;
  std::vector<std::pair<std::int64_t, std::string>> by_share, reasons;
  for (const auto& [c, n] : counts) {
    if (c.rfind("unsettled:", 0) == 0) {
      reasons.emplace_back(-n, c.substr(10));
      continue;
    }
    if (c == outside_validity_count) continue;
    total += n;
    by_share.emplace_back(-n, c);
  }
  std::sort(reasons.begin(), reasons.end());
  std::sort(by_share.begin(), by_share.end());
  auto share = [total](std::int64_t n) { return total ? 100.0 * static_cast<double>(n) / static_cast<double>(total) : 0; };
  char buf[512];
  char wall[32];
  if (seconds < 60) std::snprintf(wall, sizeof wall, "%.1f s", seconds);
  else std::snprintf(wall, sizeof wall, "%s", clock_text(seconds).c_str());
  std::snprintf(buf, sizeof buf, "gallop sweep: %lld points (%lld computed) in %s wall time on %d thread%s:",
                static_cast<long long>(total), static_cast<long long>(computed), wall, threads,
                threads == 1 ? "" : "s");
  std::string s = buf;
  for (const auto& [neg, c] : by_share) {
    std::snprintf(buf, sizeof buf, " %s %.1f%%%s", c.c_str(), share(-neg), &c == &by_share.back().second ? "" : ",");
    s += buf;
  }
  s += "\n";
  if (const auto outside = counts.find(std::string(outside_validity_count)); outside != counts.end() && outside->second > 0) {
    std::snprintf(buf, sizeof buf,
                  "gallop sweep: %lld point%s ran the rigid floor outside its validity (rigid_outside: the feet's "
                  "static Hertz sink above %.2g of their vibration); contact.model=compliant applies there\n",
                  static_cast<long long>(outside->second), outside->second == 1 ? "" : "s", rigid_sink_limit);
    s += buf;
  }
  const auto unsettled = counts.find("unsettled");
  if (unsettled != counts.end() && unsettled->second > 0) {
    std::snprintf(buf, sizeof buf,
                  "gallop sweep: %.1f%% unsettled (%lld point%s): their runs did not settle into a class within the "
                  "study's [run] bounds",
                  share(unsettled->second), static_cast<long long>(unsettled->second), unsettled->second == 1 ? "" : "s");
    s += buf;
    if (reasons.empty()) {
      s += "; raise [run] transient and impacts (and max_events, max_periods if the runs end on them) to classify "
           "more of them\n";
      return s;
    }
    // Each reason (the CSV's unsettled_reason) with what to raise for it.
    s += ":\n";
    for (const auto& [neg, reason] : reasons) {
      const char* hint = reason == "contracting"   ? "still converging onto an orbit: raise [run] transient"
                         : reason == "superstable" ? "a sticking phase, but no repeat of at most [run] max_period "
                                                     "points seen: raise [run] impacts or max_period"
                         : reason == "few_points"  ? "too few points kept: raise [run] impacts"
                                                   : "the run ended on this bound before its window filled: raise it";
      std::snprintf(buf, sizeof buf, "gallop sweep:   %s %lld (%s)\n", reason.c_str(), static_cast<long long>(-neg), hint);
      s += buf;
    }
  }
  return s;
}

}  // namespace gallop::cli
