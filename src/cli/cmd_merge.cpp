// gallop merge SHARD.csv... --out FILE [--study STUDY.toml] [--force]: interleave the shards
// of one study back into grid order (byte-identical to the unsharded run); FILE is written
// under a temporary name and renamed into place only when every shard checked out complete
// and every row is one gallop writes (SweepRowCheck; with --study, on its grid).
#include <sys/resource.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "gallop/design/errors.hpp"
#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep_csv.hpp"

namespace gallop::cli {
namespace {

struct MergeArgs {
  std::vector<std::string> shards;
  std::string out;
  std::string study;
  bool study_given = false;
  bool force = false;
};

// Every shard is open at once (the rows interleave): allow as many files as the hard limit.
void raise_open_file_limit(std::size_t wanted) {
  rlimit rl{};
  if (getrlimit(RLIMIT_NOFILE, &rl) != 0) return;
  if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < wanted + 16) {
    rl.rlim_cur = rl.rlim_max == RLIM_INFINITY ? wanted + 16 : std::min<rlim_t>(rl.rlim_max, wanted + 16);
    setrlimit(RLIMIT_NOFILE, &rl);
  }
}

int run_merge(const MergeArgs& a) {
  raise_open_file_limit(a.shards.size());
  std::vector<std::unique_ptr<std::ifstream>> files;
  std::vector<MergeInput> inputs;
  for (const std::string& path : a.shards) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
    auto f = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!*f) throw InputError(path, "cannot be read (missing, no permission, or too many open files)");
    inputs.push_back({path, f.get()});
    files.push_back(std::move(f));
  }
  // The output is never one of the inputs (same file after symlinks, or same inode),
  // --force or not: the merge reads them while it writes. An existing output is replaced
  // only by the merge of its own study, unless --force.
  if (a.out.empty()) throw InputError("--out", "empty file name");
  const OutputTarget target = resolve_output(a.out, "--out " + a.out);
  struct stat out_st {};
  const bool out_exists = ::stat(target.path.c_str(), &out_st) == 0;
  for (const std::string& path : a.shards) {
    struct stat in_st {};
    std::error_code e1, e2;
    const bool same_inode = out_exists && ::stat(path.c_str(), &in_st) == 0 && in_st.st_dev == out_st.st_dev &&
                            in_st.st_ino == out_st.st_ino;
    if (same_inode || std::filesystem::weakly_canonical(path, e1) == std::filesystem::weakly_canonical(target.path, e2))
      throw InputError("--out " + a.out, "is the input " + path + " itself; the merge would overwrite its own input");
  }
  std::optional<Study> study;
  if (a.study_given) {
    if (a.study.empty()) throw InputError("--study", "empty file name");
    study = parse_study(read_text_file(a.study), a.study);
    protect_input(a.study);  // --force or not, the study is never the output
  }
  ReplaceRule rule;
  rule.kind = "a merged sweep CSV of this study";
  rule.own = [&a](std::istream& existing) {
    std::ifstream first(a.shards.front(), std::ios::binary);
    return first && same_study_whole(existing, first);
  };
  rule.force = a.force;
  rule.at_commit = true;  // the shards' errors first
  OutputFile out(a.out, "--out", rule);
  std::string mixed;  // the shards' versions, when they differ
  const std::int64_t points = merge_shards(inputs, out.stream(), study ? &*study : nullptr, &mixed);
  out.commit();
  if (!mixed.empty())
    std::fprintf(stderr, "gallop merge: note: the shards were made by different gallop versions (%s); %s records each "
                 "in a '# version=V shards=K' line\n", InputError::printable(mixed).c_str(), a.out.c_str());
  if (isatty(STDERR_FILENO))
    std::fprintf(stderr, "gallop: merged %zu files, %lld points, into %s\n", a.shards.size(),
                 static_cast<long long>(points), a.out.c_str());
  return 0;
}

}  // namespace

void add_merge_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("merge", "merge the shard CSVs of one study (gallop sweep --shard) into grid order");
  cmd->footer(
      "Every row of every shard is checked before the merged file appears: the index, the class a name gallop "
      "writes, each number parses as one (a value not available is an empty field, never nan), true/false where a "
      "flag is; with --study every axis value is exactly its grid's. A bad row: one line FILE:LINE naming the "
      "column, exit 2, nothing written. Shards made by different gallop versions merge; the merged CSV then has "
      "one '# version=V shards=K,..' line per version instead of one '# version=V' line (and a note says so).");
  static MergeArgs args;
  cmd->add_option("shards", args.shards, "shard CSV files, in any order")->required();
  cmd->add_option("--out", args.out, "merged CSV file")->required();
  auto* study = cmd->add_option("--study", args.study,
                  "the study TOML the shards are of (its fingerprint must be theirs): check every axis value on its "
                  "grid");
  cmd->add_flag("--force", args.force, "replace an existing --out that is not this study's merged CSV (never an input, nor a .partial)");
  cmd->callback([&action, study] {
    args.study_given = study->count() > 0;
    action = [] { return run_merge(args); };
  });
}

}  // namespace gallop::cli
