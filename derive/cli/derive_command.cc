#include "cli/derive_command.h"

#include <algorithm>
#include <cctype>
#include <iostream>

#include "cli/conditions.h"
#include "cli/sim_command.h"

namespace hofa {

EmitOptions emit_options(const DeriveArguments& a) {
  check_choice(a.target, "hofa derive: --target", {"cpp", "c"});  // CLI11 checks them too: the Python module does not
  check_choice(a.precision, "hofa derive: --precision", {"double", "float"});
  EmitOptions options;
  if (a.no_cse) options.common_subexpressions = false, options.suffix = "_no_cse";
  options.dialect.c = a.target == "c";
  options.dialect.single = a.precision == "float";
  if (options.dialect.single && !options.dialect.c) throw Error({}, "hofa derive: --precision float needs --target c");
  const bool identifier = !a.name.empty() && !std::isdigit(static_cast<unsigned char>(a.name[0])) &&
                          std::all_of(a.name.begin(), a.name.end(), [](char c) {
                            return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                          });
  if (!a.name.empty() && !identifier) throw Error({}, "hofa derive: --name '" + a.name + "' is not an identifier");
  if (const std::string problem = a.name.empty() ? "" : model_name_problem(a.name); !problem.empty()) {
    throw Error({}, "hofa derive: --name " + problem);
  }
  options.name = a.name;
  return options;
}

std::unique_ptr<const Pipeline> derive_files(const std::string& spec_path, const DeriveArguments& a,
                                             const BudgetLimits& limits, std::string& written) {
  const EmitOptions options = emit_options(a);
  std::unique_ptr<const Pipeline> pipeline(new Pipeline(watched_pipeline(spec_path, options, limits)));
  const std::string directory = !a.output_directory.empty() ? a.output_directory
                                : options.dialect.single   ? "generated/c_float"
                                : options.dialect.c        ? "generated/c"
                                                           : "generated";
  const std::string name = options.file_name(pipeline->model.name);
  const std::string kept = write_generated(directory, name, pipeline->emission, spec_path);
  if (!kept.empty()) {
    std::cerr << "hofa: kept the previous output at " << printable(kept) << ": it held files hofa did not write\n";
  }
  written = directory + "/" + name + "/";
  return pipeline;
}

std::unique_ptr<const Pipeline> checked_pipeline(const std::string& spec_path, const BudgetLimits& limits) {
  std::unique_ptr<const Pipeline> pipeline(new Pipeline(watched_pipeline(spec_path, EmitOptions{}, limits)));
  (void)initial_state(*pipeline);  // what `hofa sim` will read, checked too
  Eigen::VectorXd lower, upper;
  read_limits(*pipeline, lower, upper);
  read_envelope(*pipeline, lower, upper);
  return pipeline;
}

}  // namespace hofa
