#include "cli_common.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <atomic>

#include "gallop/beam/stator_loading.hpp"
#include "gallop/design/design_keys.hpp"
#include "gallop/design/design_toml.hpp"
#include "gallop/design/device.hpp"
#include "gallop/design/errors.hpp"

namespace gallop::cli {

void DesignOptions::add_to(CLI::App& app) {
  config_opt = app.add_option("--config", configs, "design keys from a TOML file (repeatable)");
  set_opt = app.add_option("--set", sets, "set one design key, KEY=VALUE (repeatable; later wins)");
  config_opt->allow_extra_args(false)->take_all();
  set_opt->allow_extra_args(false)->take_all();
}

Design DesignOptions::build(const CLI::App& app) const {
  Design design = base();
  KeyOrigins origins;  // the --config line that set each key last (a later --set drops it)
  size_t next_config = 0, next_set = 0;
  for (const CLI::Option* opt : app.parse_order()) {
    if (opt == config_opt && next_config < configs.size()) {
      const std::string& path = configs[next_config++];
      apply_design_toml(design, read_text_file(path), path, &origins);
      protect_input(path);
    } else if (opt == set_opt && next_set < sets.size()) {
      const std::string& assignment = sets[next_set++];
      set_assignment(design, assignment);
      std::string key = assignment.substr(0, assignment.find('='));
      key.erase(0, key.find_first_not_of(" \t"));
      key.erase(key.find_last_not_of(" \t") + 1);
      origins.erase(key.substr(0, key.find('[')));
    }
  }
  try {
    validate(design);
  } catch (const InputError& e) {
    const auto at = origins.find(e.culprit());
    if (at == origins.end()) throw;
    throw InputError(at->second + ": " + e.culprit(), e.reason());
  }
  return design;
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read (missing or no permission)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
// The files this run reads and writes, by canonical path: an output may be neither an
// input (a study, a --config file) nor another output of the same run.
std::vector<std::filesystem::path>& inputs_of_run() {
  static std::vector<std::filesystem::path> paths;
  return paths;
}
std::vector<std::filesystem::path>& outputs_of_run() {
  static std::vector<std::filesystem::path> paths;
  return paths;
}
// Absolute first: weakly_canonical leaves a relative path whose file does not exist yet
// relative, so x.csv, ./x.csv and $PWD/x.csv would count as three files.
std::filesystem::path canonical_or_plain(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  if (ec) return std::filesystem::path(path).lexically_normal();
  std::filesystem::path p = std::filesystem::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : p;
}
}  // namespace

std::string event_csv_row(const Event& ev, double omega) {
  char line[512];
  std::snprintf(line, sizeof line, "%.17g,%lld,%.17g,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                ev.time.seconds(omega), static_cast<long long>(ev.time.cycle), ev.time.phase, ev.foot, to_string(ev.kind),
                ev.velocity_before, ev.velocity_after, ev.state.body.height, ev.state.body.velocity, ev.state.body.pitch,
                ev.state.body.pitch_rate);
  return line;
}

std::string section_csv_row(const SectionPoint& p) {
  char line[256];
  std::snprintf(line, sizeof line, "%lld,%.17g,%.17g,%d,%s", static_cast<long long>(p.time.cycle), p.time.phase,
                p.velocity, p.foot, to_string(p.kind));
  return line;
}

void protect_input(const std::string& path) { inputs_of_run().push_back(canonical_or_plain(path)); }

OutputTarget resolve_output(const std::string& path, const std::string& culprit) {
  namespace fs = std::filesystem;
  OutputTarget t;
  std::string p = path;
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT)
        throw InputError(culprit, std::string("cannot be written (") + std::strerror(errno) + ")");
      t.kind = OutputTarget::Kind::absent;
      break;
    }
    if (S_ISLNK(st.st_mode)) {
      if (hops >= 40) throw InputError(culprit, "is a symlink loop (more than 40 links)");
      std::error_code ec;
      fs::path target = fs::read_symlink(p, ec);
      if (ec) throw InputError(culprit, "is a symlink that cannot be read (" + ec.message() + ")");
      p = target.is_absolute() ? target.string() : (fs::path(p).parent_path() / target).string();
      continue;
    }
    const std::string via = p == path ? "" : " (the symlink's target " + p + ")";
    if (S_ISREG(st.st_mode)) t.kind = OutputTarget::Kind::regular;
    else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      t.kind = OutputTarget::Kind::stream;
      t.char_device = S_ISCHR(st.st_mode);
    } else if (S_ISDIR(st.st_mode)) throw InputError(culprit, "is a directory" + via);
    else if (S_ISSOCK(st.st_mode)) throw InputError(culprit, "is a socket" + via + ", not a file: refusing to replace it");
    else if (S_ISBLK(st.st_mode))
      throw InputError(culprit, "is a block device" + via + ": refusing to write to or replace it");
    else throw InputError(culprit, "is not a regular file" + via + ": refusing to replace it");
    break;
  }
  t.path = p;
  if (t.kind != OutputTarget::Kind::stream) {
    std::error_code ec;
    const fs::path parent = fs::path(p).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw InputError(culprit, "its folder " + parent.string() + " does not exist");
  }
  return t;
}

std::string cannot_write(int error) { return std::string("cannot be written (") + std::strerror(error) + ")"; }
std::string write_failed(int error) { return std::string("writing failed (") + std::strerror(error) + ")"; }

ReplaceRule made_by(const std::string& what, bool force) {
  const std::string head = "# gallop " + what + " version=";
  ReplaceRule rule;
  rule.kind = "a gallop " + what + " output";
  rule.own = [head](std::istream& in) {
    std::string first(head.size(), '\0');
    in.read(first.data(), static_cast<std::streamsize>(first.size()));
    return in.gcount() == static_cast<std::streamsize>(head.size()) && first == head;
  };
  rule.force = force;
  return rule;
}

void check_replace(const OutputTarget& target, const std::string& culprit, const ReplaceRule& rule) {
  if (target.kind != OutputTarget::Kind::regular) return;
  const std::string suffix = ".partial";
  const std::string& p = target.path;
  if (p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0)
    throw InputError(culprit, "is a .partial file, the rows of an interrupted sweep: never written onto, --force or "
                              "not (continue it with gallop sweep STUDY --resume, or delete it)");
  if (rule.force) return;
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0 && st.st_size == 0) return;  // nothing to lose
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(culprit, std::string("exists and cannot be read (") + std::strerror(errno) + ")");
  if (!rule.own || !rule.own(in))
    throw InputError(culprit, "exists and is not " + rule.kind + ": pass --force to replace it");
}

void add_force_flag(CLI::App& cmd, bool& force) {
  cmd.add_flag("--force", force,
               "replace existing output files that another kind of run made (never a sweep's .partial)");
}

void add_threads_option(CLI::App& cmd, int& threads) {
  cmd.add_option("--threads", threads, "worker threads (0, the default: every core the process may use)")
      ->transform(integer_in(0, 4096))
      ->capture_default_str();
}

void remove_stale_temps(const std::string& final_path) {
  namespace fs = std::filesystem;
  const fs::path fp(final_path);
  const std::string prefix = fp.filename().string() + ".tmp.";
  const fs::path dir = fp.parent_path().empty() ? fs::path(".") : fp.parent_path();
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // Exactly PID.N, both decimal.
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || dot + 1 == rest.size()) continue;
    if (rest.find_first_not_of("0123456789") != dot || rest.find_first_not_of("0123456789", dot + 1) != std::string::npos)
      continue;
    if (dot > 9) continue;  // not a pid
    const long pid = std::stol(rest.substr(0, dot));
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    ::unlink(it->path().c_str());
  }
}

namespace {
// The temporaries of this process, for the signal handler: fixed storage, no allocation.
constexpr int max_temps = 64;
constexpr std::size_t max_temp_path = 4096;
char temp_paths[max_temps][max_temp_path];
volatile std::sig_atomic_t temp_in_use[max_temps];

extern "C" void remove_temps_and_reraise(int sig) {
  for (int i = 0; i < max_temps; ++i)
    if (temp_in_use[i]) ::unlink(temp_paths[i]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_temp_cleanup() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;  // keep nohup's and sh's "ignore"
    struct sigaction sa {};
    sa.sa_handler = remove_temps_and_reraise;
    sigfillset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    ::sigaction(sig, &sa, nullptr);
  }
}
}  // namespace

TempGuard::TempGuard(const std::string& path) {
  if (path.size() >= max_temp_path) return;
  install_temp_cleanup();
  for (int i = 0; i < max_temps; ++i)
    if (!temp_in_use[i]) {
      std::memcpy(temp_paths[i], path.c_str(), path.size() + 1);
      std::atomic_signal_fence(std::memory_order_seq_cst);
      temp_in_use[i] = 1;
      slot_ = i;
      return;
    }
}

void TempGuard::release() {
  if (slot_ >= 0) temp_in_use[slot_] = 0;
  std::atomic_signal_fence(std::memory_order_seq_cst);
  slot_ = -1;
}

// The bytes of an OutputFile: buffered write(2) to a descriptor, keeping the errno of
// the first write that failed (a full disk) for the message; later writes are dropped.
class FdBuffer : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof buffer_); }
  ~FdBuffer() override { close(); }
  FdBuffer(const FdBuffer&) = delete;
  FdBuffer& operator=(const FdBuffer&) = delete;
  int error() const { return error_; }
  // Flushes and closes; false (error() says why) if any write failed.
  bool close() {
    if (fd_ < 0) return error_ == 0;
    drain();
    if (::close(fd_) != 0 && error_ == 0) error_ = errno;
    fd_ = -1;
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* at = pbase();
    while (error_ == 0 && at < pptr()) {
      const ssize_t n = ::write(fd_, at, static_cast<std::size_t>(pptr() - at));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) error_ = n < 0 ? errno : EIO;
      else at += n;
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return error_ == 0;
  }
  int fd_;
  int error_ = 0;
  char buffer_[1 << 16];
};

OutputFile::OutputFile() = default;
OutputFile::OutputFile(OutputFile&& o) noexcept { *this = std::move(o); }
OutputFile& OutputFile::operator=(OutputFile&& o) noexcept {
  if (this != &o) {
    if (!committed_) discard();
    path_ = std::move(o.path_);
    temp_ = std::move(o.temp_);
    culprit_ = std::move(o.culprit_);
    target_ = std::move(o.target_);
    commit_rule_ = std::move(o.commit_rule_);
    buffer_ = std::move(o.buffer_);
    stream_ = std::move(o.stream_);
    guard_ = std::move(o.guard_);
    committed_ = o.committed_;
    o.temp_.clear();
    o.committed_ = true;  // nothing left to discard
  }
  return *this;
}

OutputFile::OutputFile(const std::string& path, const std::string& option_name, const ReplaceRule& rule)
    : path_(path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError(option_name, "empty file name");
  culprit_ = option_name + " " + path;
  const OutputTarget target = resolve_output(path, culprit_);
  const fs::path key = canonical_or_plain(target.path);
  for (const fs::path& in : inputs_of_run())
    if (in == key) throw InputError(culprit_, "is an input of this run; it would be overwritten");
  if (rule.at_commit) {
    target_ = target;
    commit_rule_ = rule;
  } else {
    check_replace(target, culprit_, rule);
  }
  if (!target.char_device) {  // /dev/null may take any number of outputs
    for (const fs::path& out : outputs_of_run())
      if (out == key) throw InputError(culprit_, "is already another output of this run");
    outputs_of_run().push_back(key);
  }
  auto open_stream = [this](int fd) {
    buffer_ = std::make_unique<FdBuffer>(fd);
    stream_ = std::make_unique<std::ostream>(buffer_.get());
  };
  if (target.kind == OutputTarget::Kind::stream) {
    const int fd = ::open(target.path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw InputError(culprit_, cannot_write(errno));
    open_stream(fd);
    return;
  }
  path_ = target.path;  // a symlink's target is replaced; the link stays
  remove_stale_temps(path_);
  static int serial = 0;  // distinct temporaries for every output of the process
  temp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(serial++);
  guard_ = TempGuard(temp_);
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int error = errno;
    guard_.release();
    temp_.clear();
    throw InputError(culprit_, cannot_write(error));
  }
  open_stream(fd);
}

void OutputFile::discard() {
  if (buffer_) buffer_->close();
  if (!temp_.empty()) {
    std::remove(temp_.c_str());
    temp_.clear();
  }
  guard_.release();
}

OutputFile::~OutputFile() {
  if (!committed_) discard();
}

void OutputFile::commit() {
  if (commit_rule_.at_commit) {
    try {
      check_replace(target_, culprit_, commit_rule_);
    } catch (...) {
      discard();
      throw;
    }
  }
  stream_->flush();
  if (!buffer_->close()) {
    const int error = buffer_->error();
    discard();
    throw InputError(culprit_, write_failed(error));
  }
  if (!temp_.empty() && std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    discard();
    throw InputError(culprit_, write_failed(error));
  }
  guard_.release();
  committed_ = true;
}

void check_count(const char* option, long long value, long long max) {
  if (value < 0) throw InputError(option, std::to_string(value) + " is negative");
  if (value > max) throw InputError(option, std::to_string(value) + " exceeds the limit " + std::to_string(max));
}

CLI::Validator integer_in(long long lo, long long hi, std::string note) {
  return CLI::Validator(
      [lo, hi, note](std::string& text) -> std::string {
        std::string_view t = text;
        if (!t.empty() && t.front() == '+') t.remove_prefix(1);
        long long v = 0;
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (t.empty() || end != t.data() + t.size() || ec == std::errc::invalid_argument)
          return "'" + text + "' is not an integer";
        const bool above = ec == std::errc::result_out_of_range ? t.front() != '-' : v > hi;
        if (ec == std::errc::result_out_of_range || v < lo || v > hi)
          return text + " is out of range: must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" +
                 (above ? note : "");
        text = std::to_string(v);
        return "";
      },
      "", "integer");
}

std::string format_double(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, p);
}

std::string validity_warning(const ModelValidity& v, const Design& design) {
  std::string lines;
  char text[480];
  if (v.rigid_outside()) {
    const std::string floor =
        !std::isnan(design.contact.stiffness) ? "this floor (contact.stiffness)" : "floor.material=" + design.floor.material;
    std::snprintf(text, sizeof text,
                  "gallop: warning: the feet's static Hertz sink on %s is %.2g of their vibration "
                  "(validity.rigid_sink_ratio, above %.2g): a rigid floor is not this device; set contact.model=compliant\n",
                  floor.c_str(), v.rigid_sink_ratio, rigid_sink_limit);
    lines += text;
  }
  if (v.patch_off_nodes()) {
    std::snprintf(text, sizeof text,
                  "gallop: warning: the PZT patch (%.2f-%.2f mm) no longer spans the first bending mode's nodes "
                  "(%.2f, %.2f mm of stator.length %.2f mm): a patch past a node drives against itself; set pzt.length "
                  "and pzt.start to move it\n",
                  1e3 * v.patch_start_m, 1e3 * v.patch_end_m, 1e3 * v.node_left_m, 1e3 * v.node_right_m,
                  1e3 * v.stator_length_m);
    lines += text;
  }
  if (v.foot_near_end()) {
    std::snprintf(text, sizeof text,
                  "gallop: warning: foot %d is %.2f mm from a stator end (under %.0f %% of stator.length %.2f mm): "
                  "feet.positions are absolute; feet.fractions moves the feet with the length\n",
                  v.nearest_end_foot, 1e3 * v.feet_end_margin_m, 100 * ModelValidity::foot_end_margin,
                  1e3 * v.stator_length_m);
    lines += text;
  }
  return lines;
}

void warn_outside_validity(const Design& design, const BeamResponse& beam) {
  if (const std::string w = validity_warning(model_validity(design, beam), design); !w.empty())
    std::fputs(w.c_str(), stderr);
  warn_drive_limits(design, beam);
}

std::string drive_limit_warning(const Design& design, const BeamResponse& beam) {
  if (design.model.kind != ModelKind::crawler) return "";
  const StatorLoading s = stator_loading(design, beam.drive_frequency_hz);
  std::string lines;
  char text[400];
  if (s.pzt_field_v_m > design.limits.pzt_field) {
    std::snprintf(text, sizeof text,
                  "gallop: warning: the PZT field %.3g V/m (drive.voltage / pzt.thickness) is past limits.pzt_field "
                  "%.3g V/m: the patch may depole; lower drive.voltage\n",
                  s.pzt_field_v_m, design.limits.pzt_field);
    lines += text;
  }
  if (s.peak_stress_pa > design.limits.stator_stress) {
    std::snprintf(text, sizeof text,
                  "gallop: warning: the stator's peak bending stress %.3g Pa is past limits.stator_stress %.3g Pa "
                  "(fatigue); lower drive.voltage\n",
                  s.peak_stress_pa, design.limits.stator_stress);
    lines += text;
  }
  return lines;
}

void warn_drive_limits(const Design& design, const BeamResponse& beam) {
  if (const std::string w = drive_limit_warning(design, beam); !w.empty()) std::fputs(w.c_str(), stderr);
}

}  // namespace gallop::cli
