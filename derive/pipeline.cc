#include "pipeline.h"

#include "canonical_order.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace hofa {

namespace fs = std::filesystem;

namespace {

std::string base_name(const std::string& path) { return fs::path(path).filename().string(); }

}  // namespace

Pipeline::Pipeline(const std::string& spec_path, const EmitOptions& options)
    : Pipeline(read_spec(spec_path), options) {}

Pipeline::Pipeline(Spec parsed, const EmitOptions& options)
    : spec(std::move(parsed)),
      model(build_model(spec)),
      derivation(derive(model, spec)),
      emission(emit_controller(derivation, base_name(spec.path), canonical_text(spec), options)) {}

void write_generated(const std::string& directory, const std::string& model_name, const Emission& emission) {
  const fs::path root(directory);
  const fs::path target = root / model_name;
  std::error_code error;
  fs::create_directories(root, error);
  if (error) throw Error({directory, 0, 0}, "cannot create the output directory: " + error.message());

  // Stage every file in a sibling temporary directory, then swap it in with renames.
  std::mt19937_64 random(std::random_device{}());
  const std::string tag = std::to_string(random() % 1000000000ULL);
  const fs::path staging = root / ("." + model_name + ".tmp" + tag);
  const fs::path previous = root / ("." + model_name + ".old" + tag);
  const auto fail = [&](const std::string& what) {
    fs::remove_all(staging, error);
    throw Error({directory, 0, 0}, what);
  };
  fs::create_directory(staging, error);
  if (error) fail("cannot create " + staging.string() + ": " + error.message());
  for (const GeneratedFile& file : emission.files) {
    std::ofstream out(staging / file.name, std::ios::binary);
    out << file.content;
    out.close();
    if (!out) fail("cannot write " + (staging / file.name).string());
  }
  const bool existed = fs::exists(target);
  if (existed) {
    fs::rename(target, previous, error);
    if (error) fail("cannot replace " + target.string() + ": " + error.message());
  }
  fs::rename(staging, target, error);
  if (error) {
    if (existed) fs::rename(previous, target, error);
    fail("cannot move the generated files into " + target.string());
  }
  if (existed) fs::remove_all(previous, error);
}

std::string derivation_summary(const Pipeline& pipeline) {
  const Derivation& d = pipeline.derivation;
  const Model& model = pipeline.model;
  const Partition& p = d.partition;
  std::ostringstream out;
  const auto names = [](const std::vector<std::string>& v, std::size_t from, std::size_t to) {
    std::string s;
    for (std::size_t i = from; i < to; ++i) s += (i > from ? ", " : "") + v[i];
    return "[" + s + "]";
  };
  out << "model " << model.name << ": n = " << model.n() << " coordinates, r = " << model.r() << " inputs, order m = "
      << model.order << "\n";
  out << "method: " << method_name(d.method) << "\n";
  out << "partition: z1 = " << names(p.z_names, 0, p.z1_count) << ", z2 = " << names(p.z_names, p.z1_count, model.n())
      << ", u_z1 = " << names(p.uz_names, 0, p.uz1_count) << ", u_z2 = " << names(p.uz_names, p.uz1_count, model.r())
      << "\n";
  out << "Q = " << p.Q << "\nP = " << p.P << "\n";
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
      out << " + " << loop.characteristic[k] << " " << jet_name(loop.output, k);
    }
    out << " = v,  v =";
    for (std::size_t k = 0; k < loop.numerator.size(); ++k) {
      out << (k ? " + " : " ") << loop.numerator[k] << " " << jet_name(loop.output + "_ref", static_cast<int>(k));
    }
    out << ",  reference " << to_text(loop.reference) << "\n";
  }
  out << "emitted functions (operations after CSE):\n";
  for (const auto& f : pipeline.emission.functions) out << "  " << f.name << ": " << f.operations << "\n";
  return out.str();
}

}  // namespace hofa
