#pragma once
// Pieces every subcommand shares: the DESIGN options, output files that are never
// left half-written, and the error type that becomes one line and exit code 2.
#include <CLI/CLI.hpp>
#include <fstream>
#include <string>
#include <vector>

#include "gallop/analysis/classify.hpp"
#include "gallop/design/design.hpp"
#include "gallop/engine/event.hpp"

namespace gallop::cli {

// --config FILE.toml and repeated --set KEY=VALUE, applied in command-line order.
struct DesignOptions {
  std::vector<std::string> configs;
  std::vector<std::string> sets;
  CLI::Option* config_opt = nullptr;
  CLI::Option* set_opt = nullptr;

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

// A file written under a temporary name next to its destination (a symlink's target)
// and renamed into place by commit(): a run that fails or is killed leaves the old file
// untouched, and a run killed by SIGINT/SIGTERM removes its temporary. A character
// device or FIFO is written through instead. The constructor checks the destination is
// writable before any work starts.
class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const std::string& path, const std::string& option_name);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile(OutputFile&&) = default;
  OutputFile& operator=(OutputFile&&) = default;

  bool is_open() const { return stream_.is_open(); }
  std::ofstream& stream() { return stream_; }
  void commit();

 private:
  std::string path_, temp_;  // temp_ empty: a stream written through
  std::ofstream stream_;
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

}  // namespace gallop::cli
