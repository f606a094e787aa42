// The core of the emission (emitter.h): the names, the code blocks' inputs, the guarded solve,
// and the record of each function, which the target writes.
#include "codegen/emitter.h"

#include <cctype>

#include "symbolic/canonical_order.h"

namespace hofa::codegen {

using GiNaC::ex;

std::string local_name(const std::string& prefix, const std::string& name, int k) {
  return prefix + name + (k > 0 ? "_d" + std::to_string(k) : "");
}

std::vector<std::string> quoted(const std::vector<std::string>& names) {
  std::vector<std::string> q;
  for (const auto& n : names) q.push_back("\"" + n + "\"");
  return q;
}
std::string quoted_list(const std::vector<std::string>& names) { return join(quoted(names), ", "); }

std::string capitals(const std::string& name, int derivative) {
  std::string text = name;
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return derivative > 0 ? text + "_D" + std::to_string(derivative) : text;
}

Emitter::Emitter(const Derivation& d, std::string spec_name, std::string spec_digest, const EmitOptions& options,
                 const ObserverEmission& observer, std::vector<std::optional<InputLimit>> limits, const ReferencePaths* paths,
                 EmittedCode& out)
    : d_(d),
      observer_(observer),
      limits_(options.values_at_run_time ? std::vector<std::optional<InputLimit>>{} : std::move(limits)),
      paths_(options.values_at_run_time || paths == nullptr || paths->empty() ? nullptr : paths),
      options_(options),
      model_(*d.model),
      spec_name_(std::move(spec_name)),
      spec_digest_(options.values_at_run_time ? "" : std::move(spec_digest)),
      ns_(cpp_identifier(options.name.empty() ? d.model->name : options.name) + options.suffix),
      file_(options.file_name(d.model->name)),
      cse_(options.common_subexpressions),
      dialect_(options.dialect),
      c_(options.dialect.c),
      code_(out.code),
      c_declarations_(out.c_declarations),
      references_(out.references),
      functions_(out.functions) {
  for (const auto& loop : d.loops) {
    degrees_.push_back(loop.degree());
    numerator_terms_.push_back(static_cast<int>(loop.numerator.size()));
  }
}

std::unique_ptr<Target> Emitter::target() const { return c_ ? c_target_writer(*this) : cpp_header_writer(*this); }

Emitter Emitter::disturbed(EmittedCode& out) const {
  Emitter disturbed(*observer_.rejecting, spec_name_, spec_digest_, options_, {}, {}, nullptr, out);
  disturbed.own_parameters_ = model_.parameters.size();
  return disturbed;
}

double Emitter::spec_value(const ex& e) const {
  return GiNaC::ex_to<GiNaC::numeric>(at_spec_values(e, model_)).to_double();
}

detail::GainsLayout Emitter::layout() const { return {outputs(), degrees_.data(), numerator_terms_.data()}; }

ex Emitter::in_q(const ex& e) const {
  const ex in_state = d_.partition.z_to_q.empty() ? e : e.subs(d_.partition.z_to_q).expand();
  return cse_ ? factor_common(in_state) : in_state;
}

void Emitter::declare_state(CodeBlock& block) const {
  for (int k = 0; k < m(); ++k)
    for (int i = 0; i < model_.n(); ++i) {
      block.declare(model_.q[i][k], local_name("s_", model_.coordinate_names[i], k),
                    "state[" + std::to_string(k * model_.n() + i) + "]");
    }
}

void Emitter::declare_parameters(CodeBlock& block) const {
  for (std::size_t i = 0; i < model_.parameters.size(); ++i) {
    const Parameter& p = model_.parameters[i];
    if (i >= own_parameters_) {  // a disturbance of with_disturbances(): d_<coordinate>
      block.declare(p.symbol, p.name, "disturbances[" + std::to_string(i - own_parameters_) + "]");
    } else {
      block.declare(p.symbol, "p_" + p.name, "parameters[" + std::to_string(i) + "]");
    }
  }
}

void Emitter::declare_reference(CodeBlock& block) const {
  for (int o = 0; o < outputs(); ++o) {
    for (int k = 0; k < d_.reference_jets; ++k) {
      block.declare(d_.reference[o][k], local_name("r_", d_.loops[o].output, k), entry("reference", o, k, outputs()));
    }
    if (!d_.integral[o].is_zero()) {  // the integral, after the jets
      block.declare(d_.integral[o], local_name("xi_", d_.loops[o].output, 0),
                    entry("reference", o, d_.reference_jets, outputs()));
    }
  }
}

bool Emitter::integral_action() const {
  for (const GiNaC::ex& xi : d_.integral)
    if (!xi.is_zero()) return true;
  return false;
}

void Emitter::declare_gains(CodeBlock& block) const {
  int index = 0;
  for (std::size_t o = 0; o < d_.a.size(); ++o) {
    for (const auto* family : {&d_.a[o], &d_.b[o]})
      for (const auto& g : *family) {
        block.declare(g, "k_" + g.get_name(), "gains[" + std::to_string(index++) + "]");
      }
  }
}

void Emitter::declare_uz1_jets(CodeBlock& block) const {
  for (int j = 0; j < nu1(); ++j)
    for (int k = 0; k <= m(); ++k) {
      block.declare(d_.partition.uz[j][k], local_name("uz1_", d_.partition.uz_names[j], k), entry("uz1_jets", j, k, nu1()));
    }
}

void Emitter::declare_all(CodeBlock& block) const {
  declare_state(block);
  declare_parameters(block);
  declare_reference(block);
  declare_gains(block);
}

// The guarded inverses of the singular measures that `expressions` use (det_L ...).
void Emitter::guard_singularities(CodeBlock& block, const ExVector& expressions, bool gamma_too) const {
  for (const Singularity& s : d_.singularities) {
    if (!gamma_too && d_.singularities.det_Gamma && &s == &*d_.singularities.det_Gamma) continue;
    bool used = false;
    for (const ex& e : expressions) used = used || e.has(s.inverse);
    if (!used) continue;
    block.define(s.name, in_q(s.measure));
    block.declare(s.inverse, "inv_" + s.name, guarded_inverse(s.name), 1);
  }
}

// The closed-loop u_z1 jets that `expressions` use, computed first (with the guarded
// inverses they need) and bound to their names.
void Emitter::emit_intermediates(CodeBlock& block, const ExVector& expressions) const {
  // Needed: those the expressions use, and (backwards, values refer to earlier ones) theirs.
  const auto& all = d_.intermediates;
  std::vector<bool> needed(all.size(), false);
  for (std::size_t i = all.size(); i-- > 0;) {
    for (const ex& e : expressions) needed[i] = needed[i] || e.has(all[i].symbol);
    for (std::size_t later = i + 1; later < all.size() && !needed[i]; ++later) {
      needed[i] = needed[later] && all[later].value.has(all[i].symbol);
    }
  }
  std::vector<std::string> names;
  ExVector symbols, values;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!needed[i]) continue;
    names.push_back(all[i].name);
    symbols.push_back(all[i].symbol);
    values.push_back(in_q(all[i].value));
  }
  ExVector everything = values;
  everything.insert(everything.end(), expressions.begin(), expressions.end());
  guard_singularities(block, everything, false);
  ExVector later;
  for (const ex& e : expressions) later.push_back(in_q(e));
  block.define_in_order(names, symbols, values, later);
}

// Solves gain * x = rhs (square, symbolic adjugate over a guarded determinant); binds
// and returns the names of x.
// The entries are named <gain>_i_j and <gain>_rhs_i, x <prefix>i.
std::vector<std::string> Emitter::solve(CodeBlock& block, const ExMatrix& gain, const ExVector& rhs,
                                        const std::string& gain_name, const std::string& prefix,
                                        const std::string& det_name, bool guarded) const {
  const std::size_t n = rhs.size();
  ExVector flat;
  for (const auto& row : gain) flat.insert(flat.end(), row.begin(), row.end());
  flat.insert(flat.end(), rhs.begin(), rhs.end());
  const std::vector<std::string> texts = block.compute(flat);
  ExMatrix g(n, ExVector(n));
  ExVector b(n);
  // The entries' symbols are named for the canonical order, which sets the order of terms and
  // so the rounding: the same for every solve, whatever the printed names.
  std::vector<GiNaC::symbol> scratch;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const std::string index = std::to_string(i) + "_" + std::to_string(j);
      const std::string name = gain_name + "_" + index;
      block.line("const " + real() + " " + name + " = " + texts[i * n + j] + ";");
      scratch.emplace_back("gain_" + index);
      block.bind(scratch.back(), name);
      g[i][j] = scratch.back();
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name = gain_name + "_rhs_" + std::to_string(i);
    block.line("const " + real() + " " + name + " = " + texts[n * n + i] + ";");
    scratch.emplace_back("rhs_" + std::to_string(i));
    block.bind(scratch.back(), name);
    b[i] = scratch.back();
  }
  block.define(det_name, determinant(g));
  block.line("const " + real() + " inv_" + det_name + " = " +
                 (guarded ? guarded_inverse(det_name) : dialect_.literal(1.0) + " / " + det_name) + ";",
             1);
  const GiNaC::symbol inverse("inv_" + det_name);
  block.bind(inverse, "inv_" + det_name);
  const ExMatrix adj = adjugate(g);
  ExVector x;
  for (std::size_t i = 0; i < n; ++i) {
    ex value = 0;
    for (std::size_t j = 0; j < n; ++j) value += adj[i][j] * b[j];
    x.push_back((inverse * value).expand());
  }
  std::vector<std::string> names;
  const std::vector<std::string> solved = block.compute(x);
  for (std::size_t i = 0; i < n; ++i) {
    names.push_back(prefix + std::to_string(i));
    block.line("const " + real() + " " + names.back() + " = " + solved[i] + ";");
  }
  return names;
}

// Writes `result[i] = texts[i];` (the target's spelling) and the function `name` (law_interface.h)
// around the block.
void Emitter::finish(const std::string& doc, const std::string& name, CodeBlock& block,
                     const std::vector<std::string>& texts, bool guarded, int cols, const std::string& before_delivery) {
  const LawFunction& f = law_function(name);
  std::ostringstream body;
  body << block.text();
  target()->result(body, f, texts, guarded, cols, before_delivery);
  emitted(name, block.operations(), doc, body.str());
}

// Records an emitted function (a lane form is no function of the law's) and has the target write
// it with its signature (law_interface.h).
void Emitter::emitted(const std::string& name, int operations, const std::string& doc, std::string body) {
  const LawFunction& f = law_function(name);
  const std::unique_ptr<Target> writer = target();
  if (!dialect_.lanes) {
    functions_.push_back({name, operations});
    if (!f.counts_activations && mentions(body, "guard_activations")) {
      // A measure that reads a guarded divisor (det_Gamma through det_L): its clips are not counted here.
      body = "  int* const guard_activations = " + writer->null_pointer() + ";\n" + body;
    }
  }
  writer->function(f, operations, doc, std::move(body));
}

Emitter::PathArrays Emitter::path_arrays(const ReferencePaths& paths, const Dialect& dialect) {
  std::vector<std::string> pieces, degree, knots, coefficients;
  for (const auto& path : paths) {
    pieces.push_back(std::to_string(path ? path->pieces() : 0));
    degree.push_back(std::to_string(path ? path->degree : 0));
    if (!path) continue;
    for (const double t : path->knots) knots.push_back(dialect.literal(t));
    for (const double c : path->coefficients) coefficients.push_back(dialect.literal(c));
  }
  return {join(pieces, ", "), join(degree, ", "), join(knots, ", "), join(coefficients, ", ")};
}

int Emitter::operations_of(const std::string& function) const {
  for (const auto& f : functions_)
    if (f.name == function) return f.operations;
  return 0;
}

std::string Emitter::entry(const std::string& matrix, int i, int j, int rows) const {
  if (c_) return matrix + "[" + std::to_string(i + j * rows) + "]";
  return matrix + "(" + std::to_string(i) + ", " + std::to_string(j) + ")";
}

std::string Emitter::guarded_inverse(const std::string& name) const {
  return dialect_.literal(1.0) + " / " + own("guard") + "(" + name + ", margin, guard_activations)";
}

}  // namespace hofa::codegen
