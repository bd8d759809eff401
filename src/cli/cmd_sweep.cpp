// gallop sweep STUDY.toml [--threads N] [--shard K/N] [--out FILE] [--resume] [--quiet] [--force]
//
// File policy (the sweep library only produces rows in grid order):
// - the study and every grid point's design are validated before any file is touched;
// - rows go to OUT.partial, appended in grid order with write(2) as each chunk
//   completes and fdatasync'd at least once a second, under an exclusive flock;
// - when the last point is written the partial is fsync'd and renamed onto OUT, so
//   OUT is either absent, the previous file, or complete;
// - SIGINT/SIGTERM: no new point starts, those running finish and are written, the
//   partial stays and the message says how to continue; a second signal kills at once
//   (the partial is still consistent: a torn last line is dropped on resume);
// - --resume reads OUT.partial, checks its first line (study fingerprint, shard),
//   keeps the complete rows in grid order, drops a torn or corrupt tail and continues,
//   so a run killed at any moment (even SIGKILL) ends with the same bytes;
// - an existing OUT is replaced only by a rerun of the same study and shard (its first
//   line, with the fingerprint, matches), unless --force;
// - OUT a symlink: followed, the partial sits beside its target, the link stays; OUT a
//   character device or FIFO: rows written through, no partial, nothing to resume;
//   anything else that is not a regular file (directory, socket, block device): refused.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <cerrno>
#include <chrono>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "provenance.hpp"
#include "run_flags.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep.hpp"
#include "gallop/sweep/sweep_csv.hpp"

namespace gallop::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SweepArgs {
  std::string study;
  int threads = 0;
  std::string shard;
  std::string out;
  bool resume = false;
  bool quiet = false;
  bool force = false;
};

std::atomic<bool> stop_requested{false};
std::atomic<int> stop_signal{0};

extern "C" void on_stop_signal(int sig) {
  stop_signal.store(sig);
  stop_requested.store(true);
}

// SIGINT and SIGTERM (Slurm's time limit, preemption) ask the sweep to stop cleanly; the
// handler is one-shot (SA_RESETHAND), so a second signal terminates at once.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

Shard parse_shard(const std::string& text) {
  Shard s;
  // Two decimal numbers and nothing else (no sign, no spaces: " 1/2" and "+1/2" too).
  const std::size_t slash = text.find('/');
  const auto number = [&text](std::size_t from, std::size_t to, long long& v) {
    const auto [p, ec] = std::from_chars(text.data() + from, text.data() + to, v);
    return from < to && text[from] != '-' && ec == std::errc() && p == text.data() + to;
  };
  long long k = 0, n = 0;
  if (slash == std::string::npos || !number(0, slash, k) || !number(slash + 1, text.size(), n) || k < 1 || n < 1 ||
      k > n || n > 1'000'000)
    throw InputError("--shard " + text, "expected K/N with 1 <= K <= N <= 1000000 (e.g. --shard 2/8)");
  s.index = k;
  s.count = n;
  return s;
}

// --out, else [output] csv (relative to the study's folder), else STUDY.csv next to the
// study; a shard's default name gets ".shard-K-of-N" before the extension.
std::string output_path(const SweepArgs& a, const Study& study, const Shard& shard) {
  if (!a.out.empty()) return a.out;
  const fs::path study_path(a.study);
  fs::path p = study.output_csv.empty() ? study_path.parent_path() / (study_path.stem().string() + ".csv")
                                        : study_path.parent_path() / fs::path(study.output_csv);
  if (shard.count > 1)
    p = p.parent_path() / (p.stem().string() + ".shard-" + std::to_string(shard.index) + "-of-" +
                           std::to_string(shard.count) + p.extension().string());
  return p.string();
}

std::string shell_quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+./=:,@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string resume_command(const SweepArgs& a) {
  std::string cmd = "gallop sweep " + shell_quoted(a.study) + " --resume";
  if (!a.out.empty()) cmd += " --out " + shell_quoted(a.out);
  if (a.force) cmd += " --force";
  if (!a.shard.empty()) cmd += " --shard " + a.shard;
  if (a.threads > 0) cmd += " --threads " + std::to_string(a.threads);
  return cmd;
}

// OUT.partial: append-only, locked, fdatasync'd.
class PartialFile {
 public:
  explicit PartialFile(const std::string& out) : out_(out), path_(out + ".partial") {}
  ~PartialFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;

  const std::string& path() const { return path_; }
  bool exists() const {
    std::error_code ec;
    return fs::exists(path_, ec);
  }

  // Open (creating it if needed) and take the lock; `keep` bytes are kept, the rest cut.
  void open_locked() {
    // The partial is its own file: a problem with it (a folder of that name, no
    // permission) names it, not --out.
    std::error_code ec;
    if (fs::is_directory(path_, ec))
      throw InputError(path_, "is a directory where this sweep keeps its partial rows: move it away");
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(path_, std::string("cannot be written (") + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw InputError(path_, "another gallop sweep is writing it (locked)");
  }
  void truncate_to(std::uint64_t bytes) {
    if (::ftruncate(fd_, static_cast<off_t>(bytes)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0) fail();
  }
  void append(std::string_view data) {
    while (!data.empty()) {
      ssize_t n = ::write(fd_, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail();
      data.remove_prefix(static_cast<std::size_t>(n));
    }
    if (Clock::now() - last_sync_ > std::chrono::seconds(1)) sync();
  }
  void sync() {
    if (::fdatasync(fd_) != 0) fail();
    last_sync_ = Clock::now();
  }
  // fsync, rename onto OUT, fsync the folder: OUT appears complete or not at all.
  void finish() {
    if (::fsync(fd_) != 0) fail();
    if (std::rename(path_.c_str(), out_.c_str()) != 0) fail();
    ::close(fd_);
    fd_ = -1;
    fs::path dir = fs::path(out_).parent_path();
    int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }

 private:
  [[noreturn]] void fail() {
    throw InputError(path_, std::string("writing failed (") + std::strerror(errno) + ")");
  }
  std::string out_, path_;
  int fd_ = -1;
  Clock::time_point last_sync_ = Clock::now();
};

// The provenance lines of a sweep CSV: only what every shard and thread count shares
// (so merged shards keep the whole run's bytes): version, study, its [fixed] and [run].
std::vector<std::string> sweep_notes(const Study& study) {
  std::vector<std::string> notes{std::string("version=") + gallop_version()};
  for (std::string& n : study_notes(study)) notes.push_back(std::move(n));
  return notes;
}

// Run the sweep under the stop signals (SIGINT/SIGTERM finish the points started, then
// stop), hand its rows to `write`, count their classes for the closing summary, and say
// how many points failed. Both outputs (a stream, a partial file) go through here.
SweepOutcome run_counted(const Study& study, SweepOptions options, bool quiet, Progress& progress,
                         std::map<std::string, std::int64_t>& classes,
                         const std::function<void(std::string_view)>& write) {
  const int class_field = class_column(study);
  stop_requested.store(false);
  options.stop = &stop_requested;
  options.progress = [&progress](const SweepProgress& p) { progress.update(p.done, p.total, p.resumed); };
  SweepOutcome outcome;
  {
    StopSignals signals;
    outcome = run_sweep(study, options, [&](std::string_view rows) {
      write(rows);
      if (!quiet) count_classes(rows, class_field, classes, unsettled_reason_column(study));
    });
  }
  progress.clear();
  if (outcome.failed)
    std::fprintf(stderr, "gallop: %lld points failed (class 'failed' in the CSV); the first, point %lld: %s\n",
                 static_cast<long long>(outcome.failed), static_cast<long long>(outcome.first_failed),
                 outcome.first_failure.c_str());
  return outcome;
}

// OUT is a character device or a FIFO (/dev/null, a pipe to another program): the rows
// are written through in grid order as they complete; there is no partial file, so an
// interrupted run cannot be resumed (--resume has nothing to continue).
int run_sweep_to_stream(const SweepArgs& a, const Study& study, const Shard& shard, int threads,
                        const std::string& out, const std::string& culprit) {
  const int fd = ::open(out.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(culprit, std::string("cannot be written (") + std::strerror(errno) + ")");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  auto write_all = [&](std::string_view data) {
    while (!data.empty()) {
      ssize_t n = ::write(fd, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw InputError(culprit, std::string("writing failed (") + std::strerror(errno) + ")");
      data.remove_prefix(static_cast<std::size_t>(n));
    }
  };
  write_all(csv_preamble(study, shard, sweep_notes(study)));
  Progress progress("sweep", "points", a.quiet);
  std::map<std::string, std::int64_t> classes;
  SweepOptions options;
  options.threads = threads;
  options.shard = shard;
  const SweepOutcome outcome = run_counted(study, options, a.quiet, progress, classes, write_all);
  const std::int64_t total = shard_size(study.points, shard);
  if (!outcome.complete) {
    const int sig = stop_signal.load();
    std::fprintf(stderr, "gallop: interrupted after %lld of %lld points, written to %s (a stream: nothing to resume)\n",
                 static_cast<long long>(outcome.done), static_cast<long long>(total), out.c_str());
    return 128 + (sig ? sig : SIGINT);
  }
  if (!a.quiet)
    std::fprintf(stderr, "%sgallop: wrote %s\n", sweep_summary(classes, total, progress.elapsed(), threads).c_str(),
                 out.c_str());
  return 0;
}

int run_sweep_command(const SweepArgs& a) {
  if (a.threads < 0) throw InputError("--threads", std::to_string(a.threads) + " must be >= 1");
  const Shard shard = a.shard.empty() ? Shard{} : parse_shard(a.shard);
  const Study study = parse_study(read_text_file(a.study), a.study);
  const int threads = sweep_threads(a.threads);
  {
    // Every point's design, before any file is touched; a check that takes long says so
    // (after 2 s, as the sweep's progress: a terminal line, else a line every
    // GALLOP_PROGRESS_INTERVAL s; --quiet silences it).
    const auto start = Clock::now();
    std::optional<Progress> progress;
    try {
      check_grid(study, threads, [&](std::int64_t checked, std::int64_t total) {
        if (a.quiet || Clock::now() - start < std::chrono::seconds(2)) return;
        if (!progress) progress.emplace("sweep: validating", "designs", false);
        progress->update(checked, total);
      });
    } catch (const InputError&) {
      if (progress) progress->clear();  // the error's one line stands alone
      throw;
    }
    if (progress) progress->clear();
  }

  const std::string named_out = output_path(a, study, shard);
  const std::string culprit = a.out.empty() ? named_out : "--out " + named_out;
  // A symlink is followed: its target gets OUT.partial beside it and is replaced, the
  // link stays. A character device or FIFO is written through (no partial, no resume).
  const OutputTarget target = resolve_output(named_out, culprit);
  const std::string out = target.path;
  std::error_code ec;
  for (const std::string& t : {out, out + ".partial"})
    if (fs::weakly_canonical(t, ec) == fs::weakly_canonical(a.study, ec))
      throw InputError(culprit, "is the study file itself; it would be overwritten");
  if (target.kind == OutputTarget::Kind::stream) return run_sweep_to_stream(a, study, shard, threads, out, culprit);
  // An existing finished file is replaced only by a rerun of its own study (same
  // fingerprint and shard), unless --force.
  if (target.kind == OutputTarget::Kind::regular && !a.force) {
    std::ifstream done(out, std::ios::binary);
    if (!done || !has_preamble(done, study, shard))
      throw InputError(culprit, "exists and is not this study's sweep CSV (another study, shard or file): "
                                "pass --force to replace it");
  }

  PartialFile partial(out);
  const bool had_partial = partial.exists();
  if (had_partial) {
    partial.open_locked();  // fails if a running sweep holds it
    if (!a.resume)
      throw InputError(partial.path(), "an interrupted sweep left this file: continue it with --resume (" +
                                           resume_command(a) + "), or delete it to start over");
  } else {
    if (a.resume) {  // nothing to resume: done already, or start afresh
      std::ifstream done(out, std::ios::binary);
      if (done && has_preamble(done, study, shard)) {
        if (isatty(STDERR_FILENO)) std::fprintf(stderr, "gallop: %s is already complete\n", out.c_str());
        return 0;
      }
    }
    partial.open_locked();
  }
  PartialScan scan;
  if (had_partial) {
    std::ifstream in(partial.path(), std::ios::binary);
    scan = scan_partial(in, study, shard, partial.path());
  }
  partial.truncate_to(scan.valid_bytes);
  if (scan.valid_bytes == 0) partial.append(csv_preamble(study, shard, sweep_notes(study)));
  partial.sync();

  // Progress (a terminal line, else a line every GALLOP_PROGRESS_INTERVAL s) and the
  // closing summary's class counts, the resumed rows' included.
  Progress progress("sweep", "points", a.quiet);
  std::map<std::string, std::int64_t> classes;
  const int class_field = class_column(study);
  if (scan.rows > 0 && !a.quiet) {
    std::ifstream in(partial.path(), std::ios::binary);
    std::string kept(scan.valid_bytes, '\0');
    in.read(kept.data(), static_cast<std::streamsize>(kept.size()));
    count_classes(kept, class_field, classes, unsettled_reason_column(study));
  }
  SweepOptions options;
  options.threads = threads;
  options.shard = shard;
  options.first = scan.rows;
  const SweepOutcome outcome =
      run_counted(study, options, a.quiet, progress, classes, [&partial](std::string_view rows) { partial.append(rows); });
  const std::int64_t total = shard_size(study.points, shard);
  if (!outcome.complete) {
    partial.sync();
    const int sig = stop_signal.load();
    std::fprintf(stderr,
                 "gallop: interrupted after %lld of %lld points; they are kept in %s\n"
                 "gallop: continue with: %s\n",
                 static_cast<long long>(outcome.done), static_cast<long long>(total), partial.path().c_str(),
                 resume_command(a).c_str());
    return 128 + (sig ? sig : SIGINT);
  }
  partial.finish();
  if (!a.quiet)
    std::fprintf(stderr, "%sgallop: wrote %s\n",
                 sweep_summary(classes, total - scan.rows, progress.elapsed(), threads).c_str(), out.c_str());
  return 0;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("sweep", "run a study (a grid over design keys) and write its map as CSV");
  static SweepArgs args;
  cmd->add_option("study", args.study, "study file (TOML), see studies/quickstart.toml")->required();
  cmd->add_option("--threads", args.threads, "worker threads (default: every core)")->check(CLI::Range(1, 4096));
  cmd->add_option("--shard", args.shard, "run only shard K of N: the points with index % N == K-1");
  cmd->add_option("--out", args.out, "CSV file (default: [output] csv of the study, else STUDY.csv next to it)");
  cmd->add_flag("--quiet", args.quiet, "no progress lines and no closing summary on standard error");
  cmd->add_flag("--resume", args.resume, "continue an interrupted sweep from OUT.partial (safe to always pass)");
  cmd->add_flag("--force", args.force, "replace an existing OUT that is not this study's sweep CSV");
  cmd->footer(study_run_help());
  cmd->callback([&action] { action = [] { return run_sweep_command(args); }; });
}

}  // namespace gallop::cli
