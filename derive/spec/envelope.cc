// The spec's `envelope:` (docs/spec.md "envelope"): its shape, each entry at its place; which
// state entry a name is, and the bounds' values, model/envelope.h checks.
#include "spec/reader.h"

namespace hofa {

void SpecReader::read_envelope(const YAML::Node& root, Spec& spec) const {
  const YAML::Node envelope = root["envelope"];
  if (!envelope || envelope.IsNull()) return;
  if (!envelope.IsMap()) fail(envelope, "envelope must be a map of state entry: [lower, upper]");
  for (const auto& entry : envelope) {
    Text name = scalar(entry.first, "an envelope key");
    if (!entry.second.IsSequence() || entry.second.size() != 2) {
      fail(entry.second, "the envelope of '" + name.text + "' must be [lower, upper]");
    }
    spec.envelope.push_back({std::move(name), scalar(entry.second[0], "a lower bound"),
                             scalar(entry.second[1], "an upper bound")});
  }
}

}  // namespace hofa
