// gallop sweep STUDY.toml [--threads N] [--shard K/N] [--out FILE] [--resume] [--quiet] [--force]
//
// File policy (the sweep library only produces rows in grid order):
// - the study and every grid point's design are validated before any file is touched;
// - rows go to OUT.partial, appended in grid order with write(2) as each chunk
//   completes and fdatasync'd at least once a second, under an exclusive flock;
// - when the last point is written the partial is fsync'd and renamed onto OUT, so
//   OUT is either absent, the previous file, or complete;
// - SIGINT/SIGTERM: no new point starts and those running stop within a fraction of a
//   second (a point checks the flag as it simulates; its row is not written, a resume
//   computes it), the partial stays and the message says how to continue; a second
//   signal kills at once (the partial is still consistent: a torn last line is dropped
//   on resume); a signal the sweep inherited as ignored (a background job of a script)
//   stays ignored;
// - --resume reads OUT.partial, checks its first line (study fingerprint, shard),
//   keeps the complete rows in grid order, drops a torn or corrupt tail and continues,
//   so a run killed at any moment (even SIGKILL) ends with the same bytes;
// - an existing OUT is replaced only by a rerun of the same study and shard (its first
//   line, with the fingerprint, matches), unless --force (check_replace, the rule of
//   every output); OUT is never an existing .partial;
// - a partial that holds no row (empty, a torn or bare preamble: a run that failed to
//   write, a full disk) is started over by a plain run, and removed by a run that fails
//   before it wrote a row (it never blocks the next run);
// - exit code 0: OUT complete; 3: OUT complete but some points failed (class `failed`);
//   2: bad input or an unwritable output; 128 + signal: interrupted (the partial stays);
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
// handler is one-shot (SA_RESETHAND), so a second signal terminates at once. A signal
// ignored when the sweep started (nohup, a script's background job) stays ignored.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    for (int i = 0; i < 2; ++i) {
      installed_[i] = ::sigaction(signals_[i], nullptr, &old_[i]) == 0 && old_[i].sa_handler != SIG_IGN &&
                      ::sigaction(signals_[i], &sa, nullptr) == 0;
    }
  }
  ~StopSignals() {
    for (int i = 0; i < 2; ++i)
      if (installed_[i]) ::sigaction(signals_[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr int signals_[2] = {SIGINT, SIGTERM};
  struct sigaction old_[2] {};
  bool installed_[2] = {false, false};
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

// OUT.partial: append-only, locked, fdatasync'd. Once armed (the run writes into it),
// a partial left without a row and without keep() (a write failed before the first row)
// is removed, so it never blocks the next run.
class PartialFile {
 public:
  explicit PartialFile(const std::string& out) : out_(out), path_(out + ".partial") {}
  ~PartialFile() {
    if (fd_ < 0) return;
    if (armed_ && !has_rows_) ::unlink(path_.c_str());  // still under our lock
    ::close(fd_);
  }
  void arm() { armed_ = true; }
  void has_rows() { has_rows_ = true; }
  void keep() { armed_ = false; }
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
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(path_, cannot_write(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      throw InputError(path_, "another gallop sweep is writing it (locked)");
    }
    fd_ = fd;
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
  [[noreturn]] void fail() { throw InputError(path_, write_failed(errno)); }
  std::string out_, path_;
  int fd_ = -1;
  bool has_rows_ = false, armed_ = false;
  Clock::time_point last_sync_ = Clock::now();
};

// The provenance lines of a sweep CSV: only what every shard and thread count shares
// (so merged shards keep the whole run's bytes): version, study, its [fixed] and [run].
std::vector<std::string> sweep_notes(const Study& study) {
  std::vector<std::string> notes{std::string("version=") + gallop_version()};
  for (std::string& n : study_notes(study)) notes.push_back(std::move(n));
  return notes;
}

// Run the sweep under the stop signals (SIGINT/SIGTERM stop the points running, then
// the sweep), hand its rows to `write`, count their classes for the closing summary and
// the exit code, and say how many points failed. Both outputs (a stream, a partial
// file) go through here.
SweepOutcome run_counted(const Study& study, SweepOptions options, Progress& progress,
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
      count_classes(rows, class_field, classes, unsettled_reason_column(study), rigid_outside_column(study));
    });
  }
  progress.clear();
  if (outcome.failed)
    std::fprintf(stderr, "gallop: %lld point%s failed (class 'failed' in the CSV); the first, point %lld: %s\n",
                 static_cast<long long>(outcome.failed), outcome.failed == 1 ? "" : "s",
                 static_cast<long long>(outcome.first_failed), outcome.first_failure.c_str());
  return outcome;
}

// The exit code of a complete output: 0, or failed_points_exit when some of its rows (this
// run's or resumed ones) are `failed`, said in one line, so a dependent job (Slurm's
// afterok merge) does not run on a map with holes.
constexpr int failed_points_exit = 3;
int complete_exit(const std::map<std::string, std::int64_t>& classes, std::int64_t total, const std::string& out) {
  const auto failed = classes.find("failed");
  if (failed == classes.end() || failed->second == 0) return 0;
  std::fprintf(stderr, "gallop: %s is complete, but %lld of its %lld points failed: exit code %d\n", out.c_str(),
               static_cast<long long>(failed->second), static_cast<long long>(total), failed_points_exit);
  return failed_points_exit;
}

// The classes of the rows in the first `bytes` of a sweep CSV file (the resumed rows, a
// finished file), read a block of whole lines at a time (memory stays flat).
void count_file_classes(const std::string& path, std::uint64_t bytes, const Study& study,
                        std::map<std::string, std::int64_t>& classes) {
  std::ifstream in(path, std::ios::binary);
  std::string text, block(1 << 20, '\0');
  while (bytes > 0 && in) {
    in.read(block.data(), static_cast<std::streamsize>(std::min<std::uint64_t>(bytes, block.size())));
    const std::size_t got = static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount()));
    if (got == 0) break;
    bytes -= got;
    text.append(block, 0, got);
    const std::size_t cut = bytes == 0 ? text.size() : text.rfind('\n') + 1;  // npos + 1 = 0: keep reading
    count_classes(std::string_view(text).substr(0, cut), class_column(study), classes, unsettled_reason_column(study),
                  rigid_outside_column(study));
    text.erase(0, cut);
  }
}

// OUT is a character device or a FIFO (/dev/null, a pipe to another program): the rows
// are written through in grid order as they complete; there is no partial file, so an
// interrupted run cannot be resumed (--resume has nothing to continue).
int run_sweep_to_stream(const SweepArgs& a, const Study& study, const Shard& shard, int threads,
                        const std::string& out, const std::string& culprit) {
  const int fd = ::open(out.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(culprit, cannot_write(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  auto write_all = [&](std::string_view data) {
    while (!data.empty()) {
      ssize_t n = ::write(fd, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw InputError(culprit, write_failed(n < 0 ? errno : EIO));
      data.remove_prefix(static_cast<std::size_t>(n));
    }
  };
  write_all(csv_preamble(study, shard, sweep_notes(study)));
  Progress progress("sweep", "points", a.quiet);
  std::map<std::string, std::int64_t> classes;
  SweepOptions options;
  options.threads = threads;
  options.shard = shard;
  const SweepOutcome outcome = run_counted(study, options, progress, classes, write_all);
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
  return complete_exit(classes, total, out);
}

// Every point's design, before any file is touched; a check that takes long says so
// (after 2 s, as the sweep's progress: a terminal line, else a line every
// GALLOP_PROGRESS_INTERVAL s; --quiet silences it).
void check_study_grid(const Study& study, int threads, bool quiet) {
  const auto start = Clock::now();
  std::optional<Progress> progress;
  try {
    check_grid(study, threads, [&](std::int64_t checked, std::int64_t total) {
      if (quiet || Clock::now() - start < std::chrono::seconds(2)) return;
      if (!progress) progress.emplace("sweep: validating", "designs", false);
      progress->update(checked, total);
    });
  } catch (const InputError&) {
    if (progress) progress->clear();  // the error's one line stands alone
    throw;
  }
  if (progress) progress->clear();
}

// Opens OUT.partial for this run (locked): a plain run refuses one that holds rows (an
// interrupted sweep: --resume continues it) and starts over one that holds none; what
// it keeps is returned. nullopt: --resume found OUT complete already.
std::optional<PartialScan> open_partial(PartialFile& partial, const SweepArgs& a, const Study& study,
                                        const Shard& shard, const std::string& out) {
  PartialScan scan;
  if (partial.exists()) {
    partial.open_locked();  // fails if a running sweep holds it
    std::ifstream in(partial.path(), std::ios::binary);
    bool refuse = false;
    try {
      scan = scan_partial(in, study, shard, partial.path());
      refuse = !a.resume && scan.rows > 0;
    } catch (const InputError&) {
      if (a.resume) throw;
      refuse = true;  // another study's rows: not ours to start over
    }
    if (refuse)
      throw InputError(partial.path(), "an interrupted sweep left this file: continue it with --resume (" +
                                           resume_command(a) + "), or delete it to start over");
  } else {
    if (a.resume) {  // nothing to resume: done already, or start afresh
      std::ifstream done(out, std::ios::binary);
      if (done && has_preamble(done, study, shard)) return std::nullopt;
    }
    partial.open_locked();
  }
  partial.arm();
  if (scan.rows > 0) partial.has_rows();
  partial.truncate_to(scan.valid_bytes);
  if (scan.valid_bytes == 0) partial.append(csv_preamble(study, shard, sweep_notes(study)));
  partial.sync();
  return scan;
}

int run_sweep_command(const SweepArgs& a) {
  const Shard shard = a.shard.empty() ? Shard{} : parse_shard(a.shard);
  const Study study = parse_study(read_text_file(a.study), a.study);
  const int threads = sweep_threads(a.threads);
  check_study_grid(study, threads, a.quiet);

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
  // fingerprint and shard), unless --force: the rule of every output.
  ReplaceRule rule;
  rule.kind = "this study's sweep CSV (another study, shard or file)";
  rule.own = [&](std::istream& in) { return has_preamble(in, study, shard); };
  rule.force = a.force;
  check_replace(target, culprit, rule);

  const std::int64_t total = shard_size(study.points, shard);
  std::map<std::string, std::int64_t> classes;  // the closing summary's, the resumed rows' included
  PartialFile partial(out);
  const std::optional<PartialScan> opened = open_partial(partial, a, study, shard, out);
  if (!opened) {
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "gallop: %s is already complete\n", out.c_str());
    count_file_classes(out, fs::file_size(out, ec), study, classes);
    return complete_exit(classes, total, out);
  }
  const PartialScan scan = *opened;
  if (scan.rows > 0) count_file_classes(partial.path(), scan.valid_bytes, study, classes);

  // Progress (a terminal line, else a line every GALLOP_PROGRESS_INTERVAL s).
  Progress progress("sweep", "points", a.quiet);
  SweepOptions options;
  options.threads = threads;
  options.shard = shard;
  options.first = scan.rows;
  const SweepOutcome outcome = run_counted(study, options, progress, classes, [&partial](std::string_view rows) {
    partial.append(rows);
    partial.has_rows();
  });
  partial.keep();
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
  return complete_exit(classes, total, out);
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("sweep", "run a study (a grid over design keys) and write its map as CSV");
  static SweepArgs args;
  cmd->add_option("study", args.study, "study file (TOML), see studies/quickstart.toml")->required();
  add_threads_option(*cmd, args.threads);
  cmd->add_option("--shard", args.shard, "run only shard K of N: the points with index % N == K-1");
  cmd->add_option("--out", args.out, "CSV file (default: [output] csv of the study, else STUDY.csv next to it)");
  cmd->add_flag("--quiet", args.quiet, "no progress lines and no closing summary on standard error");
  cmd->add_flag("--resume", args.resume, "continue an interrupted sweep from OUT.partial (safe to always pass)");
  cmd->add_flag("--force", args.force, "replace an existing OUT that is not this study's sweep CSV (never a .partial)");
  cmd->footer(study_run_help() +
              "\nA study's [tolerance] table (docs/tolerance.md): KEY = DELTA lines (\"feet.positions[0]\" = 5e-4); every "
              "point also runs its perturbed designs (designs = \"one_at_a_time\", the default: each key alone at "
              "+/- DELTA; \"corners\"; \"random\" with samples and seed) and writes tolerance_speed_min_m_s, "
              "tolerance_speed_max_m_s, tolerance_class_kept, tolerance_designs.\n"
              "\nExit codes: 0 the map is complete; 3 the map is complete but some points failed (class 'failed'); "
              "2 bad input or an unwritable output; 128 + N stopped by signal N (SIGINT, SIGTERM: within a fraction "
              "of a second, the partial kept for --resume; a signal inherited as ignored stays ignored).");
  cmd->callback([&action] { action = [] { return run_sweep_command(args); }; });
}

}  // namespace gallop::cli
