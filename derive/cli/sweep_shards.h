// The records of a sweep's shards (`hofa sweep --shard K/N --json F`, sweep_report.h) read back
// and merged (`hofa sweep merge`). A shard is untrusted input (SECURITY.md): a regular file of at
// most kMaxShardBytes, read as the JSON hofa writes and nothing else (no YAML: no anchors, no
// aliases, no tags), its names the identifiers hofa writes.
#pragma once

#include <hofa/sweep.h>
#include <hofa/sweep_report.h>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace hofa {

// The most a shard may hold: 256 MiB, 449,639 trials of the seed (two outputs, two inputs) with
// a baseline, 844,134 without, with every number at its longest. `hofa sweep --shard` refuses a
// slice whose records could pass it (max_shard_bytes), so that every shard hofa writes, merge
// reads: the largest sweep of the seed (1e9 trials) in 1,193 shards or more, 2,236 with a baseline.
inline constexpr std::size_t kMaxShardBytes = std::size_t{256} << 20;

struct Shard {
  SweepHeader header;
  std::string shard;  // "K/N"
  std::vector<TrialRecord> records;
};

// The bytes that shard_json of `trials` trials of this sweep can take at most (every number at
// its longest).
[[nodiscard]] std::size_t max_shard_bytes(const SweepHeader& header, const std::string& shard, long trials);

// The text of the shard file at `path`: a regular file (no device, FIFO or directory) of at most
// kMaxShardBytes, or hofa::Error naming it.
[[nodiscard]] std::string read_shard_file(const std::string& path);

// A shard's text (`name` for messages): its header and records, each field checked, or
// hofa::Error placed at the fault (name:line:col).
[[nodiscard]] Shard parse_shard(const std::string& name, const std::string& text);

// Whether two shards' headers are of one sweep: the same model, trials, settings, controllers,
// outputs, inputs and tolerances.
[[nodiscard]] bool same_sweep(const SweepHeader& a, const SweepHeader& b);

// The shards (each named for messages) as one sweep: its header and its records in trial order.
[[nodiscard]] std::pair<SweepHeader, std::vector<TrialRecord>> merge_shards(const std::vector<std::string>& names,
                                                                            std::vector<Shard> shards);

// The summary of the whole sweep from its shards' texts, (name, text) each: hofa sweep merge's
// JSON, exactly that of the run without shards. Throws hofa::Error naming the shard at fault.
[[nodiscard]] std::string merged_summary_json(const std::vector<std::pair<std::string, std::string>>& shards);

}  // namespace hofa
