// `hofa derive` and `hofa check`: the pipeline of a spec, its files written or its summary shown.
#pragma once

#include <memory>
#include <string>

#include "pipeline/pipeline.h"
#include "symbolic/budget.h"

namespace hofa {

// What `hofa derive` writes: the target, its precision and the name of its files.
struct DeriveArguments {
  std::string output_directory;  // default: generated, generated/c or generated/c_float
  bool no_cse = false;
  std::string target = "cpp", precision = "double", name;
};

// The emit options of `hofa derive`, checked: hofa::Error for float without the C target or a
// name that is not an identifier.
[[nodiscard]] EmitOptions emit_options(const DeriveArguments& arguments);

// `hofa derive`: the spec's pipeline, its generated directory written; `written` is its path.
[[nodiscard]] std::unique_ptr<const Pipeline> derive_files(const std::string& spec_path, const DeriveArguments& arguments,
                                                           const BudgetLimits& limits, std::string& written);

// `hofa check`: the spec's pipeline, with what `hofa sim` reads besides (the start, the limits)
// checked too.
[[nodiscard]] std::unique_ptr<const Pipeline> checked_pipeline(const std::string& spec_path, const BudgetLimits& limits);

}  // namespace hofa
