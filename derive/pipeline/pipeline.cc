#include "pipeline/pipeline.h"

#include "pipeline/staging.h"
#include "report/derivation_report.h"
#include "symbolic/canonical_order.h"
#include "symbolic/code_block.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace hofa {

namespace fs = std::filesystem;

namespace {

// The spec's file name as the generated files show it (in a // comment, a Markdown comment):
// printable ASCII only, so a line break in a file name can never end the comment and become code.
std::string base_name(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  for (char& c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f || c == '\\') c = '?';
  }
  return name;
}

}  // namespace

Pipeline::Pipeline(const std::string& spec_path, const EmitOptions& options, const BudgetLimits& limits)
    : Pipeline(read_spec(spec_path), options, limits) {}

Pipeline::Pipeline(Spec parsed, const EmitOptions& options, const BudgetLimits& limits) : spec(std::move(parsed)) {
  const Budget budget(limits);
  try {
    model = build_model(spec);
    observer = read_observer(spec, model);
    derivation = derive(model, spec);
    std::vector<std::string> outputs;
    for (const LoopDesign& loop : derivation.loops) outputs.push_back(loop.output);
    mission = read_mission(spec, model, outputs, derivation.reference_jets);
    reference_paths = hofa::reference_paths(spec, outputs, derivation.reference_jets, mission ? &*mission : nullptr);
    if (observer && !observer->disturbed.empty()) {
      disturbed_model = with_disturbances(model, *observer);
      rejecting = derive(*disturbed_model, spec);
      if (rejecting->method != derivation.method || !(rejecting->partition.Q - derivation.partition.Q).is_zero_matrix() ||
          !(rejecting->partition.P - derivation.partition.P).is_zero_matrix()) {
        throw Error(spec.observer->where, "hofa: the observer's disturbances change the partition; give it under hofa:");
      }
    }
    Budget::stage("code emission");
    // hofa sim's law names no file: a copy of the spec under another name is the same law (cached).
    const std::string spec_name = options.values_at_run_time ? "a spec of " + model.name : base_name(spec.path);
    emission = emit_controller(derivation, spec_name, canonical_text(spec), options,
                               {observer ? &*observer : nullptr, rejecting ? &*rejecting : nullptr},
                               options.dialect.c ? read_input_limits(spec, model) : std::vector<std::optional<InputLimit>>{},
                               &reference_paths);
    if (!options.dialect.c && !options.values_at_run_time) {  // the C target and hofa sim's law: code only
      Budget::stage("derivation report");
      emission.files.push_back({options.file_name(model.name) + ".md",
                                derivation_report(derivation, base_name(spec.path), emission.functions)});
    }
    derivation_seconds = budget.elapsed();
    peak_nodes = budget.peak_nodes();
  } catch (const Error& e) {
    if (!e.where().file.empty()) throw;
    throw Error({spec.path, 0, 0}, e.message());  // (a BudgetExceeded ends here too: nothing searches past this)
  } catch (const std::bad_alloc&) {
    throw UnplacedFailure({spec.path, 0, 0}, std::string("out of memory in stage '") + Budget::current_stage() + "'");
  } catch (const std::exception& e) {  // GiNaC's: a pole, a division by zero met while deriving
    throw UnplacedFailure({spec.path, 0, 0}, std::string("stage '") + Budget::current_stage() + "' failed: " + e.what());
  }
}

namespace {

// The files `hofa derive` writes for `model_name`, in any target: all that a directory it
// replaces may hold.
std::vector<std::string> derived_file_names(const std::string& model_name) {
  return {model_name + ".h", model_name + ".c", model_name + ".md"};
}

// Refuses to replace `target` unless it is a directory that holds nothing but regular files
// of `names` (what hofa derive writes), none of them `input`: a user's directory, a file, a
// device or a link at DIR/<model> stays as it was.
void check_replaceable(const std::string& target, const std::vector<std::string>& names, const std::string& input) {
  struct stat s {};
  if (::lstat(target.c_str(), &s) != 0) return;  // nothing there
  const std::string refusal = "hofa derive replaces only a directory it wrote, and this ";
  const std::string advice = "; remove it or choose another output directory";
  if (S_ISLNK(s.st_mode)) throw Error({target, 0, 0}, refusal + "is a symbolic link" + advice);
  if (!S_ISDIR(s.st_mode)) throw Error({target, 0, 0}, refusal + "is not a directory" + advice);
  struct stat spec {};
  const bool spec_known = ::stat(input.c_str(), &spec) == 0;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(target, error)) {
    const std::string name = entry.path().filename().string();
    struct stat e {};
    const bool regular = ::lstat(entry.path().c_str(), &e) == 0 && S_ISREG(e.st_mode);
    if (!regular || std::find(names.begin(), names.end(), name) == names.end()) {
      throw Error({target, 0, 0}, refusal + "holds '" + name + "', which hofa does not write" + advice);
    }
    if (spec_known && e.st_dev == spec.st_dev && e.st_ino == spec.st_ino) {
      throw Error({target, 0, 0}, refusal + "holds the spec itself ('" + name + "')" + advice);
    }
  }
  if (error) throw Error({target, 0, 0}, "cannot read the previous output: " + error.message());
}

}  // namespace

std::string write_generated(const std::string& directory, const std::string& model_name, const Emission& emission,
                            const std::string& spec_path) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw Error({directory, 0, 0}, "cannot create the output directory: " + error.message());
  const std::string target = directory + "/" + model_name;
  const std::vector<std::string> names = derived_file_names(model_name);
  check_replaceable(target, names, spec_path);
  remove_stale_staging(directory, model_name);
  StagingDirectory staging(directory, model_name);
  for (const GeneratedFile& file : emission.files) {
    if (std::find(names.begin(), names.end(), file.name) == names.end()) {
      throw std::logic_error("write_generated: " + file.name + " is not a name derived_file_names() lists");
    }
    write_new_file(staging.path() + "/" + file.name, file.content);
  }
  // mkdtemp made it private; the output is as readable as any directory the user creates.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  fs::permissions(staging.path(), static_cast<fs::perms>(0777 & ~mask), error);
  return staging.publish(target, names);
}

std::string derivation_summary(const Pipeline& pipeline) {
  const Derivation& d = pipeline.derivation;
  const Model& model = pipeline.model;
  const Partition& p = d.partition;
  std::ostringstream out;
  const auto names = [](const std::vector<std::string>& v, std::size_t from, std::size_t to) {
    return "[" + join({v.begin() + from, v.begin() + to}, ", ") + "]";
  };
  out << "model " << model.name << ": n = " << model.n() << " coordinates, r = " << model.r() << " inputs, order m = "
      << model.order << "\n";
  out << "method: " << method_name(d.method) << "\n";
  out << "partition: z1 = " << names(p.z_names, 0, p.z1_count) << ", z2 = " << names(p.z_names, p.z1_count, model.n())
      << ", u_z1 = " << names(p.uz_names, 0, p.uz1_count) << ", u_z2 = " << names(p.uz_names, p.uz1_count, model.r());
  std::vector<std::string> combinations;  // the rows that are combinations, as written (or found by the search)
  for (std::size_t i = 0; i < p.z_written.size(); ++i)
    if (p.z_written[i].text != p.z_names[i]) combinations.push_back(p.z_names[i] + " = " + p.z_written[i].text);
  for (std::size_t j = 0; j < p.uz_written.size(); ++j)
    if (p.uz_written[j].text != p.uz_names[j]) combinations.push_back(p.uz_names[j] + " = " + p.uz_written[j].text);
  if (!combinations.empty()) out << "  (" << join(combinations, ", ") << ")";
  out << "\n";
  out << "Q = " << to_text(p.Q) << "\nP = " << to_text(p.P) << "\n";
  out << "conditions checked:\n";
  for (const auto& c : d.checks) out << "  ok  " << c << "\n";
  for (int i = 0; i < p.z1_count; ++i) {
    out << "psi[" << i << "]  (30) = " << to_text(d.psi[i]) << "\n";
    out << "zeta[" << i << "] (30) = [";
    for (std::size_t l = 0; l < d.zeta[i].size(); ++l) out << (l ? ", " : "") << to_text(d.zeta[i][l]);
    out << "]\n";
  }
  for (int j = 0; j < p.uz1_count; ++j) out << p.uz_names[j] << " = alpha (41) = " << to_text(d.alpha[j]) << "\n";
  for (const Singularity& s : d.singularities) out << s.name << " = " << to_text(s.measure) << "   (" << s.meaning << ")\n";
  for (std::size_t i = 0; i < d.Gamma.size(); ++i) {
    out << "Gamma[" << i << "] (exact law) = [";
    for (std::size_t j = 0; j < d.Gamma[i].size(); ++j) out << (j ? ", " : "") << to_text(d.Gamma[i][j]);
    out << "]\n";
  }
  out << "closed loop:\n";
  for (std::size_t o = 0; o < d.loops.size(); ++o) {
    const LoopDesign& loop = d.loops[o];
    out << "  " << loop.output << "^(" << loop.degree() << ")";
    for (int k = loop.degree() - 1; k >= 0; --k) {
      out << " + " << printable_coefficient(loop.characteristic[k]) << " " << jet_name(loop.output, k);
    }
    out << " = v,  v =";
    for (std::size_t k = 0; k < loop.numerator.size(); ++k) {
      out << (k ? " + " : " ") << printable_coefficient(loop.numerator[k]) << " "
          << jet_name(loop.output + "_ref", static_cast<int>(k));
    }
    out << ",  reference " << to_text(loop.reference) << "\n";
    out << "    roots " << roots_text(characteristic_roots(loop)) << (loop.formed.empty() ? "" : "  (" + loop.formed + ")")
        << "\n";
    if (loop.integral) {
      out << "    integral action: the law integrates xi = int (" << loop.output << " - " << loop.output
          << "_ref) dt and assigns " << jet_name(loop.output, loop.order()) << " with -"
          << printable_coefficient(loop.characteristic[0]) << " xi\n";
    }
  }
  out << "budget: " << pipeline.derivation_seconds << " s, largest expression " << pipeline.peak_nodes
      << " nodes\n";
  out << "emitted functions (operations after CSE):\n";
  for (const auto& f : pipeline.emission.functions) out << "  " << f.name << ": " << f.operations << "\n";
  return out.str();
}

}  // namespace hofa
