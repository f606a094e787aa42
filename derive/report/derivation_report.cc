#include "report/derivation_report.h"

#include <sstream>

#include "symbolic/canonical_order.h"
#include "version.h"

namespace hofa {
namespace {

std::string display(const std::string& math) { return "$$\n" + math + "\n$$\n\n"; }

// The report, section by section, into one stream.
class Report {
 public:
  Report(const Derivation& d, std::ostream& out) : d_(d), model_(*d.model), out_(out) {
    for (const Singularity& s : d.singularities) names_[s.inverse] = "\\left(" + s.latex + "\\right)^{-1}";
    for (const auto& i : d.intermediates)
      if (!i.latex.empty()) names_[i.symbol] = i.latex;
  }

  void model() {
    out_ << "## Model\n\n";
    for (int i = 0; i < model_.n(); ++i) {
      GiNaC::ex rhs = model_.f[i];
      for (int j = 0; j < model_.r(); ++j) rhs += model_.B[i][j] * model_.u[j][0];
      out_ << display(highest(model_.coordinate_names[i], model_.order) + " = " +
                      latex(model_.implicit ? rhs : rhs.expand()));
    }
  }

  void partition() {
    const Partition& p = d_.partition;
    out_ << "## Partition\n\n$z = Q q$ with $z = (" << symbols(p.z_names) << ")$, the first " << p.z1_count
         << " forming $z_1$; $u = P u_z$ with $u_z = (" << symbols(p.uz_names) << ")$, the first " << p.uz1_count
         << " forming $u_{z1}$.\n\n"
         << display("Q = " + matrix(p.Q) + ", \\qquad P = " + matrix(p.P));
    out_ << "## Conditions checked\n\n";
    for (const auto& c : d_.checks) out_ << "- " << c << "\n";
    out_ << "\n";
  }

  void paper_form() {
    out_ << "## Paper form: psi and zeta, eq. (26)-(30)\n\n"
         << "$z_1^{(2m)} = \\psi + \\zeta\\, z_2^{(m)}$, with the $u_{z1}$ derivatives as signals:\n\n";
    for (std::size_t i = 0; i < d_.psi.size(); ++i) {
      out_ << display("\\psi_{" + std::to_string(i + 1) + "} = " + latex(d_.psi[i]));
      out_ << display("\\zeta_{" + std::to_string(i + 1) + "} = " + row(d_.zeta[i]));
    }
  }

  void leftover_law() {
    out_ << "## Leftover law, eq. (21), (41)\n\n";
    for (std::size_t j = 0; j < d_.alpha.size(); ++j) {
      out_ << display(latex(GiNaC::symbol(d_.partition.uz_names[j])) + " = " + latex(d_.alpha[j]));
    }
  }

  void exact_law() {
    out_ << "## Exact law\n\n"
         << "With $u_{z1} = \\alpha$ differentiated along the closed loop, $z_1^{(2m)} = \\Phi + \\Gamma u_{z2}$ "
            "and $u_{z2} = \\Gamma^{-1}(v_1 - A z_1^{(0\\sim 2m-1)} - \\Phi)$, where\n\n";
    for (std::size_t i = 0; i < d_.Gamma.size(); ++i) {
      out_ << display("\\Gamma_{" + std::to_string(i + 1) + "} = " + row(d_.Gamma[i]));
    }
    out_ << "in terms of the closed-loop jets of $u_{z1}$ (computed first by the generated code):\n\n";
    for (const auto& i : d_.intermediates) out_ << display(latex(i.symbol) + " = " + latex(i.value));
  }

  void singular_set() {
    out_ << "## Singular set (Remark 3)\n\n";
    if (d_.singularities.empty()) out_ << "None: every divisor of the laws is constant.\n\n";
    for (const Singularity& s : d_.singularities) {
      out_ << "- `" << s.name << "`, " << s.meaning << ", vanishes where\n\n" << display(latex(s.measure) + " = 0");
    }
  }

  void closed_loop() {
    out_ << "## Closed loop\n\n";
    for (const LoopDesign& loop : d_.loops) {
      std::string lhs = highest(loop.output, loop.degree());
      for (int k = loop.degree() - 1; k >= 0; --k) lhs += " + " + latex(printable_coefficient(loop.characteristic[k])) + " " + jet(loop.output, k);
      std::string v;
      for (std::size_t k = 0; k < loop.numerator.size(); ++k) {
        v += (k ? " + " : "") + latex(printable_coefficient(loop.numerator[k])) + " " + highest(loop.output + "_ref", static_cast<int>(k));
      }
      out_ << display(lhs + " = " + v);
    }
  }

  void functions(const std::vector<EmittedFunction>& functions) {
    out_ << "## Generated functions\n\n| function | operations (after CSE) |\n| --- | --- |\n";
    for (const auto& f : functions) out_ << "| `" << f.name << "` | " << f.operations << " |\n";
  }

 private:
  std::string latex(const GiNaC::ex& e) const { return to_latex(e, names_); }
  std::string jet(const std::string& name, int k) const { return latex(GiNaC::symbol(jet_name(name, k))); }
  // name^(k): dots up to the third derivative, else a parenthesized order.
  std::string highest(const std::string& name, int k) const {
    return k <= 3 ? jet(name, k) : latex(GiNaC::symbol(name)) + "^{(" + std::to_string(k) + ")}";
  }
  std::string symbols(const std::vector<std::string>& names) const {
    std::string text;
    for (std::size_t i = 0; i < names.size(); ++i) text += (i ? ", " : "") + latex(GiNaC::symbol(names[i]));
    return text;
  }
  std::string matrix(const GiNaC::matrix& M) const {
    std::string text = "\\begin{bmatrix}";
    for (unsigned i = 0; i < M.rows(); ++i) {
      for (unsigned j = 0; j < M.cols(); ++j) text += (j ? " & " : "") + latex(M(i, j));
      text += i + 1 < M.rows() ? " \\\\ " : "";
    }
    return text + "\\end{bmatrix}";
  }
  std::string row(const ExVector& entries) const {
    std::string text = "\\begin{bmatrix}";
    for (std::size_t j = 0; j < entries.size(); ++j) text += (j ? " & " : "") + latex(entries[j]);
    return text + "\\end{bmatrix}";
  }

  const Derivation& d_;
  const Model& model_;
  std::ostream& out_;
  LatexNames names_;
};

}  // namespace

std::string derivation_report(const Derivation& d, const std::string& spec_name,
                              const std::vector<EmittedFunction>& functions) {
  std::ostringstream out;
  out << "<!-- Autogenerated by hofa " << kVersion << " from " << spec_name << ". Do NOT modify by hand. -->\n"
      << "# " << d.model->name << ": derivation report\n\n"
      << "Method: **" << method_name(d.method) << "**.\n\n";
  Report report(d, out);
  report.model();
  report.partition();
  if (d.partition.z1_count > 0) report.paper_form();
  if (d.partition.uz1_count > 0) report.leftover_law();
  if (d.partition.z1_count > 0) report.exact_law();
  report.singular_set();
  report.closed_loop();
  report.functions(functions);
  return out.str();
}

}  // namespace hofa
