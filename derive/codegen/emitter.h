// The emission of a derived model inside codegen/ (emit_controller.h is its interface), by role:
//  - Emitter, the core (emitter.cc): the derivation and the options, the dialect and the names,
//    the CSE'd code blocks and their inputs, solve with its guard, and the record of each
//    function;
//  - what each function computes, by family: PlantFamily (plant.cc), LawFamily (laws.cc),
//    ObserverFamily (observer.cc), JetFamily (jets.cc: the closed-loop, output and reference jets
//    and the singular measures), LaneFamily (lanes.cc: the lane forms and the fused sampled loop);
//  - how a target writes it, a Target chosen once by the dialect: the C++ header's writer
//    (cpp_header.cc) or the C target's (c_functions.cc), whose header and source are
//    c_target.cc's and its own functions c_control_step.cc's; the spec's tables that both print
//    (tables.cc).
// A family or a writer is a copy of the core that writes into the same EmittedCode.
#pragma once

#include <hofa/sampled_loop.h>  // header-only: the gains layout

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "codegen/emit_controller.h"
#include "codegen/law_interface.h"
#include "symbolic/code_block.h"

namespace hofa::codegen {

// A C++ identifier for a jet: theta'' -> theta_d2.
[[nodiscard]] std::string local_name(const std::string& prefix, const std::string& name, int k);
[[nodiscard]] std::vector<std::string> quoted(const std::vector<std::string>& names);
[[nodiscard]] std::string quoted_list(const std::vector<std::string>& names);
// A spec's name in capitals, a derivative as _D<k>: X_D1 for x'.
[[nodiscard]] std::string capitals(const std::string& name, int derivative = 0);

// What the emission writes: the functions' code, the C target's declarations, the references'
// code where they are a unit of their own, and the record of the functions.
struct EmittedCode {
  std::ostringstream code;
  std::ostringstream c_declarations;  // the C target's header: each function's declaration
  std::string references;             // reference_jets, where options.references_apart
  std::vector<EmittedFunction> functions;
};

class Target;

class Emitter {
 public:
  Emitter(const Derivation& d, std::string spec_name, std::string spec_digest, const EmitOptions& options,
          const ObserverEmission& observer, std::vector<std::optional<InputLimit>> limits, const ReferencePaths* paths,
          EmittedCode& out);

  // Every function of the law, in the order of the header, and the target's files.
  [[nodiscard]] Emission run();

 protected:
  // A constant of the model at the spec's parameter values (Q and P may hold parameters).
  [[nodiscard]] double spec_value(const GiNaC::ex& e) const;

  int n1() const { return d_.partition.z1_count; }
  int nu1() const { return d_.partition.uz1_count; }
  int nu2() const { return model_.r() - nu1(); }
  int m() const { return model_.order; }
  int outputs() const { return static_cast<int>(d_.output_rows.size()); }
  // The gains layout of the header (runtime/include/hofa/sampled_loop.h), over degrees_ and
  // numerator_terms_: the sizes of the gains and of the output jets too.
  [[nodiscard]] detail::GainsLayout layout() const;
  int output_jet_count() const { return layout().linear_state(outputs()); }
  // Whether a loop integrates its error: the reference arrays then have a column of integrals
  // after the jets (law_abi.h integral_action).
  [[nodiscard]] bool integral_action() const;
  int reference_columns() const { return d_.reference_jets + (integral_action() ? 1 : 0); }
  int gain_count() const { return layout().characteristic(outputs()); }

  // Entry (i, j) of a column-major matrix argument of `rows` rows: "m(i, j)" in C++, "m[i + j rows]" in C.
  [[nodiscard]] std::string entry(const std::string& matrix, int i, int j, int rows) const;
  // A function of the header's own: "detail::guard" in C++, "<model>_guard" in C.
  std::string own(const std::string& name) const { return c_ ? file_ + "_" + name : "detail::" + name; }
  // An emitted function as called from another: "exact_law", or "<model>_exact_law" in C.
  std::string law(const std::string& name) const { return c_ ? file_ + "_" + name : name; }
  std::string real() const { return dialect_.real(); }
  // The C target's path type (path.h): hofa_path, or in float hofa_path_float.
  std::string c_path() const { return dialect_.single ? "hofa_path_float" : "hofa_path"; }
  // 1 / the guarded divisor `name` (Remark 3).
  [[nodiscard]] std::string guarded_inverse(const std::string& name) const;
  // The C target's macro <MODEL>_<NAME>.
  std::string macro(const std::string& name) const { return capitals(file_ + "_" + name); }
  std::string huge() const { return dialect_.single ? "HUGE_VALF" : "HUGE_VAL"; }

  // Expressions in z are emitted in the state's q, in a run-independent shape.
  [[nodiscard]] GiNaC::ex in_q(const GiNaC::ex& e) const;

  void declare_state(CodeBlock& block) const;
  void declare_parameters(CodeBlock& block) const;
  void declare_reference(CodeBlock& block) const;
  void declare_gains(CodeBlock& block) const;
  void declare_uz1_jets(CodeBlock& block) const;
  void declare_all(CodeBlock& block) const;
  void guard_singularities(CodeBlock& block, const ExVector& expressions, bool gamma_too) const;
  void emit_intermediates(CodeBlock& block, const ExVector& expressions) const;
  std::vector<std::string> solve(CodeBlock& block, const ExMatrix& gain, const ExVector& rhs, const std::string& gain_name,
                                 const std::string& prefix, const std::string& det_name, bool guarded = true) const;
  void finish(const std::string& doc, const std::string& name, CodeBlock& block, const std::vector<std::string>& texts,
              bool guarded, int cols = 1, const std::string& before_delivery = "");
  void emitted(const std::string& name, int operations, const std::string& doc, std::string body);
  [[nodiscard]] int operations_of(const std::string& function) const;

  // The paths' arrays as initializer texts: pieces and degree per output, knots, coefficients
  // (hofa_path's layout, path.h), the numbers as the dialect's literals.
  struct PathArrays {
    std::string pieces, degree, knots, coefficients;
  };
  [[nodiscard]] static PathArrays path_arrays(const ReferencePaths& paths, const Dialect& dialect);

  // The writer of this dialect's target, over this core.
  [[nodiscard]] std::unique_ptr<Target> target() const;
  // The core of the derivation with disturbances (the rejecting law's), writing into `out`.
  [[nodiscard]] Emitter disturbed(EmittedCode& out) const;

  const Derivation& d_;
  ObserverEmission observer_;
  std::vector<std::optional<InputLimit>> limits_;  // per input; empty: no limits (or hofa sim's law)
  const ReferencePaths* paths_;  // the spec's, as data in reference_jets (nullptr: none, or hofa sim's law, given them at run time)
  EmitOptions options_;
  std::size_t own_parameters_ = static_cast<std::size_t>(-1);  // where disturbances begin among the parameters
  const Model& model_;
  std::string spec_name_;
  std::string spec_digest_;
  std::string ns_;    // the namespace
  std::string file_;  // the file names
  bool cse_;
  Dialect dialect_;
  bool c_;  // the C target
  std::vector<int> degrees_, numerator_terms_;  // per output: d_o and p_o + 1
  std::ostringstream& code_;
  std::ostringstream& c_declarations_;
  std::string& references_;
  std::vector<EmittedFunction>& functions_;
};

// The plant (eq. 2) and its parts, drift and input matrix.
class PlantFamily : public Emitter {
 public:
  explicit PlantFamily(const Emitter& core) : Emitter(core) {}
  void plant();
  void plant_parts();
};

// The laws: leftover (eq. 21, 41), exact, saturated, and the paper form (eq. 30, 33) with its
// psi, zeta and P.
class LawFamily : public Emitter {
 public:
  explicit LawFamily(const Emitter& core) : Emitter(core) {}
  void leftover_law();
  void exact_law(const std::string& name = "exact_law", const std::string& note = "");
  void psi();
  void zeta();
  void paper_law();
  void input_map_at();
  void saturated_law();
  void allocated_law();

 private:
  void fully_actuated_exact_law(const std::string& name, const std::string& note);
  void zero_disturbances_are_the_exact_law(CodeBlock& block) const;
  void paper_inputs(CodeBlock& block) const;
};

// The extended-state observer's step and the law that rejects its disturbances.
class ObserverFamily : public Emitter {
 public:
  explicit ObserverFamily(const Emitter& core) : Emitter(core) {}
  void observer_step();
  void rejecting_law();
};

// The jets along the closed loop, the singular measures and the references' jets.
class JetFamily : public Emitter {
 public:
  explicit JetFamily(const Emitter& core) : Emitter(core) {}
  void closed_loop_uz1_jets();
  void output_jets();
  void singularity_measures();
  void reference_jets();
};

// The C++ header's lane forms and its fused sampled loop (sampled_run, sampled_lanes).
class LaneFamily : public Emitter {
 public:
  explicit LaneFamily(const Emitter& core) : Emitter(core) {}
  void lane_functions();
  void sampled_run();

 private:
  // plant_parts and exact_law over lanes, where the model's are closed forms (an implicit plant,
  // and a fully actuated law, run lane by lane through the scalar ones in ExactLanes).
  bool lane_plant() const { return !model_.implicit; }
  // The exact law in the lanes: where there is z1, and no integrals (each lane's own, where the
  // lane law reads one reference for all).
  bool lane_law() const { return n1() > 0 && !integral_action(); }
  void lane_system();
};

// The spec's values and names and the index families, which both targets print (tables.cc).
class Tables : public Emitter {
 public:
  explicit Tables(const Emitter& core) : Emitter(core) {}

 protected:
  // The index of every entry of an array a firmware author indexes, by name (the C header's
  // <MODEL>_<family>_<NAME> and the C++ header's index::<family>_<NAME>): the spec's names in
  // capitals, a derivative as _D<k> (X_D1 is x'), in the arrays' order.
  struct IndexFamily {
    std::string family, array;  // PARAMETER, what it indexes
    std::vector<std::pair<std::string, int>> entries;  // NAME, index
  };
  // The spec's values and names, for either target.
  struct SpecValues {
    std::vector<double> parameters, gains, output_map, input_map;
    std::vector<std::string> output_names, parameter_names, gain_names, singularity_names, disturbance_names;
  };
  [[nodiscard]] std::vector<std::string> literals(const std::vector<double>& values) const;
  [[nodiscard]] std::vector<IndexFamily> index_families() const;
  [[nodiscard]] SpecValues spec_values() const;
};

// How a target writes what the families compute: a function's result and signature, the few
// bodies whose shape is the target's, and the files.
class Target : public Tables {
 public:
  explicit Target(const Emitter& core) : Tables(core) {}
  virtual ~Target() = default;

  // `result[i] = texts[i];` (row-major texts of a `cols`-column result), non-finite entries
  // zeroed where `guarded`, and the result delivered.
  virtual void result(std::ostream& body, const LawFunction& f, const std::vector<std::string>& texts, bool guarded,
                      int cols, const std::string& before_delivery = "") const = 0;
  // The spec's reference paths as data (before reference_jets), and the statement that applies
  // them to the local `result` of reference_jets.
  virtual void path_data(std::ostream& out, const ReferencePaths& paths) const = 0;
  [[nodiscard]] virtual std::string path_call() const = 0;
  // The local `result` of `size` entries as f's result.
  virtual void deliver(std::ostream& body, const LawFunction& f, std::size_t size) const = 0;
  // The function f around `body`, with its signature (law_interface.h).
  virtual void function(const LawFunction& f, int operations, const std::string& doc, std::string body) const = 0;
  // A null pointer: nullptr or NULL.
  virtual std::string null_pointer() const = 0;
  // An implicit plant's parts: the plant at u = 0 and at each unit input.
  virtual void plant_parts_from_plant(CodeBlock& block, int operations) const = 0;
  // The fully actuated exact law's u_z, the leftover law's, as `uz`.
  virtual void call_leftover_law(CodeBlock& block) const = 0;
  // The rejecting law's first line: with d = 0, the exact law.
  virtual void undisturbed_is_exact(CodeBlock& block, int disturbances) const = 0;
  // The observer's bandwidths, per coordinate.
  virtual std::string observer_bandwidth() const = 0;
  // The observer's prediction: one RK4 step of the rate, `disturbance_rate(indent)` the
  // disturbances' part of it, into the local `result` of `estimate_size` entries.
  virtual void observer_prediction(std::ostream& body, int estimate_size,
                                   const std::function<std::string(const std::string&)>& disturbance_rate) const = 0;
  // The saturated law's body: the leftover law, u_z1 held, the paper form and P.
  virtual std::string saturated_law_body() const = 0;
  // The allocated law's body: the saturated law, its input allocated, the z1 loop closed again.
  virtual std::string allocated_law_body() const = 0;
  // The target's files, after its own functions.
  virtual std::vector<GeneratedFile> files() = 0;
};

[[nodiscard]] std::unique_ptr<Target> cpp_header_writer(const Emitter& core);
[[nodiscard]] std::unique_ptr<Target> c_target_writer(const Emitter& core);

// The C target's header and source around the functions' code (c_target.cc).
class CTargetFiles : public Tables {
 public:
  explicit CTargetFiles(const Emitter& core) : Tables(core) {}
  [[nodiscard]] std::vector<GeneratedFile> files() const;

 private:
  // The C header's static const arrays; an empty one is left out.
  struct CArray {
    std::string type, name;
    std::vector<std::string> values;
    std::string comment;
  };
  std::string c_header() const;
  void c_index_macros(std::ostream& h) const;
  std::vector<CArray> c_arrays() const;
  std::string c_law_entry() const;
  static std::string c_sine(const std::string& code);
  std::string c_source() const;
};

// The C target's own functions (docs/design.md §4): input limits, u_z1 range and control step.
class CControlStep : public Emitter {
 public:
  explicit CControlStep(const Emitter& core) : Emitter(core) {}
  void functions();

 private:
  bool saturable() const { return operations_of("saturated_law") > 0; }
  void c_function(const std::string& name, const std::string& result, const std::string& parameters,
                  const std::string& doc, int operations, const std::string& body);
  int c_operations(const std::string& name) const { return c_operations_.at(name); }
  void input_limits();
  void uz1_range();
  void control_step();
  int integrate(std::ostream& body) const;

  std::map<std::string, int> c_operations_;  // the C target's own functions (c_function) by name: operations
};

}  // namespace hofa::codegen
