#pragma once
// Pieces every subcommand shares: the DESIGN options, output files that are never
// left half-written, and the error type that becomes one line and exit code 2.
#include <CLI/CLI.hpp>
#include <fstream>
#include <functional>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/analysis/validity.hpp"
#include "gallop/design/device.hpp"
#include "gallop/beam/beam.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/event.hpp"

namespace gallop::cli {

// --config FILE.toml and repeated --set KEY=VALUE, applied in command-line order.
struct DesignOptions {
  std::vector<std::string> configs;
  std::vector<std::string> sets;
  CLI::Option* config_opt = nullptr;
  CLI::Option* set_opt = nullptr;
  // What the keys apply over: the tool's default, the device (device.hpp); gallop bench
  // takes the thesis' Paper I model, on which its regimes are defined.
  Design (*base)() = device_design;

  void add_to(CLI::App& app);
  // Builds and validates the design (throws InputError naming the key or file).
  Design build(const CLI::App& app) const;
};

// Reads a whole text file; throws InputError(path) if it cannot.
std::string read_text_file(const std::string& path);

// The rows of --events and --section files (simulate and orbit share them).
inline constexpr const char* event_csv_header =
    "time_s,cycle,phase,foot,kind,velocity_before,velocity_after,height,velocity,pitch,pitch_rate";
inline constexpr const char* section_csv_header = "cycle,phase,velocity,foot,kind";
std::string event_csv_row(const Event& ev, double omega_rad_s);
std::string section_csv_row(const SectionPoint& p);

// Records a file this run reads (a study, a --config file), so that no OutputFile of
// the same run may replace it.
void protect_input(const std::string& path);

// Where an output path really goes. A symlink is followed (to its final target, which
// is then replaced, so the link stays); a character device or FIFO is a stream, written
// through (no temporary, no rename: /dev/null stays /dev/null); a missing path or a
// regular file is written under a temporary name and renamed into place. Anything else
// that exists (a directory, a socket, a block device) is refused with InputError naming
// `culprit`, as is a path whose folder does not exist.
struct OutputTarget {
  enum class Kind { absent, regular, stream };
  Kind kind = Kind::absent;
  std::string path;   // symlinks resolved
  bool char_device = false;
};
OutputTarget resolve_output(const std::string& path, const std::string& culprit);

// The one rule for what an output may replace (every --out, --events and --section, a
// sweep's OUT, merge's): an existing regular file only if it is empty, this output's own
// kind (a rerun: `own` reads the file from its start and says so), or with --force; a
// `.partial` (an interrupted sweep's rows) never, --force or not.
struct ReplaceRule {
  std::string kind;                         // what `own` accepts, for the message ("a basins CSV")
  std::function<bool(std::istream&)> own;   // empty: nothing but --force
  bool force = false;
  bool at_commit = false;  // OutputFile checks at commit, not at open (merge: its inputs' errors first)
};
// A rerun of the output that provenance_comment(what, ...) begins ("# gallop WHAT version=").
ReplaceRule made_by(const std::string& what, bool force);
// Throws InputError(culprit, why) when `target` may not be replaced under `rule`.
void check_replace(const OutputTarget& target, const std::string& culprit, const ReplaceRule& rule);
// --force on a command whose outputs follow made_by.
void add_force_flag(CLI::App& cmd, bool& force);

// "cannot be written (REASON)" / "writing failed (REASON)", REASON the OS's (strerror):
// the same words from every command.
std::string cannot_write(int error);
std::string write_failed(int error);

// --threads N: worker threads, 0 (the default) every core the process may use.
void add_threads_option(CLI::App& cmd, int& threads);

// Removes the temporaries `final_path.tmp.PID.N` that a killed run (SIGKILL, power loss)
// left next to `final_path`: only names of exactly that form whose PID is not alive.
void remove_stale_temps(const std::string& final_path);

// A temporary output path removed if SIGINT, SIGTERM or SIGHUP kill the process (the
// handler unlinks every registered path, then re-raises the signal with its default
// disposition). Registration is a fixed table of char arrays, async-signal-safe.
class TempGuard {
 public:
  TempGuard() = default;
  explicit TempGuard(const std::string& path);
  ~TempGuard() { release(); }
  TempGuard(const TempGuard&) = delete;
  TempGuard& operator=(const TempGuard&) = delete;
  TempGuard(TempGuard&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  TempGuard& operator=(TempGuard&& o) noexcept {
    if (this != &o) {
      release();
      slot_ = o.slot_;
      o.slot_ = -1;
    }
    return *this;
  }
  void release();  // the path is no longer a temporary (renamed, or removed)

 private:
  int slot_ = -1;
};

class FdBuffer;

// A file written under a temporary name next to its destination (a symlink's target)
// and renamed into place by commit(): a run that fails or is killed leaves the old file
// untouched, and a run killed by SIGINT/SIGTERM removes its temporary. A character
// device or FIFO is written through instead. The constructor checks the destination is
// writable, and that `rule` lets it be replaced, before any work starts. A write that
// fails (a full disk) is reported by commit() with the OS's reason; the temporary goes.
class OutputFile {
 public:
  OutputFile();
  OutputFile(const std::string& path, const std::string& option_name, const ReplaceRule& rule);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile(OutputFile&&) noexcept;
  OutputFile& operator=(OutputFile&&) noexcept;

  bool is_open() const { return stream_ != nullptr; }
  std::ostream& stream() { return *stream_; }
  void commit();

 private:
  void discard();  // close and remove the temporary
  std::string path_, temp_, culprit_;  // temp_ empty: a stream written through
  OutputTarget target_;
  ReplaceRule commit_rule_;            // a rule checked at commit (at_commit)
  std::unique_ptr<FdBuffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
  TempGuard guard_;
  bool committed_ = false;
};

// A count a user may ask for (option `option`): non-negative, at most `max`.
void check_count(const char* option, long long value, long long max);

// The check of an integer option, on its text before CLI11 converts it (CLI11 clamps
// 99999999999999999999, wraps -1 into an unsigned and reads 010 as octal): decimal digits,
// a sign allowed, within [lo, hi], else "'TEXT' is not an integer" or "TEXT is out of
// range: must be in [lo, hi]" (+ `note` above hi). The text is rewritten in plain decimal.
CLI::Validator integer_in(long long lo, long long hi, std::string note = "");

// Shortest round-trip text of a double (locale independent).
std::string format_double(double v);

// One warning line (ending in '\n') per premise the design leaves (validity.hpp: the
// rigid floor's sink, the patch off the nodes, a foot near an end), else "";
// warn_outside_validity prints them on standard error.
std::string validity_warning(const ModelValidity& validity, const Design& design);
void warn_outside_validity(const Design& design, const BeamResponse& beam);
// One warning line per drive limit (limits.pzt_field, limits.stator_stress) the design's
// drive exceeds (stator_loading.hpp); "" within them. warn_drive_limits prints them (and
// warn_outside_validity does too).
std::string drive_limit_warning(const Design& design, const BeamResponse& beam);
void warn_drive_limits(const Design& design, const BeamResponse& beam);

}  // namespace gallop::cli
