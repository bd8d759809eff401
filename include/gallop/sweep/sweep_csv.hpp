#pragma once
// The sweep CSV: its layout, shards, the resume scan of a partial file and the merge of
// shard files. Everything works on streams the caller opens (no file policy here).
//
// Layout (every sweep CSV, whole or shard, finished or partial):
//   # gallop sweep format=8 points=T shard=K/N fingerprint=0123456789abcdef
//   # provenance lines (what made the file; csv_preamble below)
//   index,<axis key>...,<the result columns of output_columns.hpp>[,<its basin columns>]
//   one row per point in increasing index (grid order); empty field = not available
// csv_listing() (`gallop columns`) names every field with its unit and meaning; the
// contract: docs/architecture.md, "The sweep CSV".
// Formats: 2 out_of_model and max_pitch_run_rad; 3 sticks and the [basins] columns;
// 4 unsettled_reason and mean_indentation; 5 speed_m_s, speed_stderr_m_s, slip_fraction
// and gait_repeats; 6 rigid_sink_ratio and outside_validity; 7 output_power_w and
// output_power_stderr_w (load.force), input_power_w and efficiency; 8 the names of
// simulate --json (floquet_modulus_max, contact_force_mean_n_0, contact_force_peak_n_0,
// mean_indentation_m_0, window_transient_points, window_kept_points, rigid_outside; the
// old ones: tools/gallop_tools/readers.py, FORMAT_7_RENAMES). The format is in the
// fingerprint: no resume or merge across formats.
// A whole run is shard 1/1, so a merge of shards is byte-identical to it.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "gallop/sweep/study.hpp"
#include "gallop/sweep/sweep_point.hpp"

namespace gallop {

// Shard K of N (1 <= K <= N) holds the points whose index i has i % N == K - 1:
// interleaved, so the costly regions of a map spread evenly over the shards.
struct Shard {
  std::int64_t index = 1;  // K
  std::int64_t count = 1;  // N
};
std::int64_t shard_size(std::int64_t total, const Shard& shard);
// Grid index of the `ordinal`-th point of a shard.
inline std::int64_t shard_point(const Shard& shard, std::int64_t ordinal) {
  return shard.index - 1 + ordinal * shard.count;
}

// The first line (format, size, shard, fingerprint), one `# NOTE` line per note (the
// provenance: what made the file; nothing that depends on the shard or the threads, so
// a merge of shards keeps the whole run's bytes) and the column header, each with '\n'.
// Resume and merge accept any `#` lines (or none, as older files have) between the
// first line and the header; merge keeps shard 1's.
std::string csv_preamble(const Study& study, const Shard& shard, const std::vector<std::string>& notes = {});
// The study's own provenance notes: its file name and fingerprint, its non-default
// [fixed] keys and its [run] options.
std::vector<std::string> study_notes(const Study& study);
int csv_columns(const Study& study);

// One field of a sweep CSV as `gallop columns` lists it.
struct ColumnListing {
  std::string name;
  std::string unit;
  std::string json;     // its key in simulate --json ("" when simulate has none)
  std::string meaning;
};
// Every field of a sweep CSV of `study` in header order: index, the axes (the unit that
// of the design key), the result columns, with [basins] the basin columns. Without a
// study: every field a sweep can write, the axes as one "<axis key>" entry.
std::vector<ColumnListing> csv_listing(const Study* study);
// The field (from 0) of the class, the unsettled_reason and the rigid_outside column in a row.
int class_column(const Study& study);
int unsettled_reason_column(const Study& study);
int rigid_outside_column(const Study& study);
// One row, with '\n', appended to `out`.
void append_csv_row(std::string& out, const Study& study, std::int64_t index, const PointResult& result);

struct PartialScan {
  std::uint64_t valid_bytes = 0;  // keep this prefix; 0 = rewrite from scratch (empty or torn preamble)
  std::int64_t rows = 0;          // complete rows in that prefix: resume at this shard ordinal
};
// Scan a partial sweep file: the preamble must be the study's (else InputError naming
// `name`); then complete rows in grid order are kept, a torn or corrupt tail dropped.
PartialScan scan_partial(std::istream& in, const Study& study, const Shard& shard, const std::string& name);

// Does `in` start with the preamble of this study and shard? (a finished output file).
bool has_preamble(std::istream& in, const Study& study, const Shard& shard);

// Is `whole` a whole (shard 1/1) sweep CSV of the study `shard` (any shard) is from?
// Both are read from their start: first lines only.
bool same_study_whole(std::istream& whole, std::istream& shard);

struct MergeInput {
  std::string name;  // for messages
  std::istream* in = nullptr;
};
// Interleave complete shards of one study back into grid order, streaming. Throws
// InputError naming the file for a foreign study, a repeated or missing shard, a
// torn, incomplete or out-of-order shard, and naming the file and line for a row this
// gallop does not write (SweepRowCheck: class names, numbers; with `study`, whose
// fingerprint must be the shards', every axis value on its grid). The provenance lines
// are shard 1's; when the shards' `# version=` lines differ, one `# version=V shards=K,..`
// line per version replaces it and `mixed_versions` (if given) lists them, else it is
// left empty. Returns the points written.
std::int64_t merge_shards(const std::vector<MergeInput>& inputs, std::ostream& out, const Study* study = nullptr,
                          std::string* mixed_versions = nullptr);

}  // namespace gallop
