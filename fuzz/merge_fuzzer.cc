// libFuzzer target of `hofa sweep merge`'s shard reader (derive/cli/sweep_shards.h): the input
// is one shard, or two split at kSplit, read by parse_shard and merged by merged_summary_json.
// Every input must end in a summary or a hofa::Error (never a crash, a hang or a sanitizer's
// report), and a shard that reads must read back the same from the text hofa writes for it
// (shard_json): its numbers to the bit, a null tolerance as null.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <hofa/error.h>

#include "cli/sweep_shards.h"

namespace {

constexpr char kSplit[] = "\n--- shard ---\n";

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_outcome(const hofa::RunOutcome& a, const hofa::RunOutcome& b) {
  return a.diverged == b.diverged && a.finite == b.finite && same(a.steady_rms, b.steady_rms) &&
         same(a.saturated_fraction, b.saturated_fraction);
}

bool same_shard(const hofa::Shard& a, const hofa::Shard& b) {
  const hofa::SweepHeader &x = a.header, &y = b.header;
  bool equal = x.model == y.model && x.trials == y.trials && x.settings == y.settings &&
               x.controllers == y.controllers && x.outputs == y.outputs && x.inputs == y.inputs &&
               x.tolerance.absolute.size() == y.tolerance.absolute.size() &&
               x.tolerance.relative.size() == y.tolerance.relative.size() && a.shard == b.shard &&
               a.records.size() == b.records.size();
  for (std::size_t c = 0; equal && c < x.tolerance.absolute.size(); ++c) {
    equal = same(x.tolerance.absolute[c], y.tolerance.absolute[c]) && same(x.tolerance.relative[c], y.tolerance.relative[c]);
  }
  for (std::size_t r = 0; equal && r < a.records.size(); ++r) {
    const hofa::TrialRecord &p = a.records[r], &q = b.records[r];
    equal = p.trial == q.trial && p.controllers.size() == q.controllers.size();
    for (std::size_t c = 0; equal && c < p.controllers.size(); ++c) equal = same_outcome(p.controllers[c], q.controllers[c]);
  }
  return equal;
}

// A shard that reads, written as hofa writes it and read again, is the same shard.
void check_round_trip(const hofa::Shard& shard) {
  const std::string text = hofa::shard_json(shard.header, shard.shard, shard.records);
  try {
    if (same_shard(hofa::parse_shard("written", text), shard)) return;
    std::fprintf(stderr, "the shard read back differs:\n%s\n", text.c_str());
  } catch (const hofa::Error& e) {
    std::fprintf(stderr, "the shard hofa wrote does not read: %s\n%s\n", e.what(), text.c_str());
  }
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find(kSplit);
  std::vector<std::pair<std::string, std::string>> shards;
  if (split == std::string::npos) {
    shards = {{"a.json", input}};
  } else {
    shards = {{"a.json", input.substr(0, split)}, {"b.json", input.substr(split + std::strlen(kSplit))}};
  }
  for (const auto& [name, text] : shards) {
    hofa::Shard shard;
    try {
      shard = hofa::parse_shard(name, text);
    } catch (const hofa::Error&) {
      continue;
    }
    check_round_trip(shard);
  }
  try {
    (void)hofa::merged_summary_json(shards);
  } catch (const hofa::Error&) {
  }
  return 0;
}
