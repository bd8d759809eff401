#pragma once
// The sweep CSV: its layout, shards, the resume scan of a partial file and the merge of
// shard files. Everything works on streams the caller opens (no file policy here).
//
// Layout (every sweep CSV, whole or shard, finished or partial): the parsed first line
// `# gallop sweep format=F points=T shard=K/N fingerprint=HEX`, the provenance `#` lines,
// the header `index,<axis key>...,class,period,...`, then one row per point in increasing
// index (grid order); empty field = not available. Columns, units and the current
// format: docs/architecture.md, "The sweep CSV".
// A whole run is shard 1/1, so a merge of shards is byte-identical to it.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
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
// The field (from 0) of the class and of the unsettled_reason column in a row.
int class_column(const Study& study);
int unsettled_reason_column(const Study& study);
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
// torn, incomplete or out-of-order shard. Returns the points written.
std::int64_t merge_shards(const std::vector<MergeInput>& inputs, std::ostream& out);

}  // namespace gallop
