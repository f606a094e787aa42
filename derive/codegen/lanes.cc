// The C++ header's lane forms and its fused sampled loop (runtime/include/hofa/sampled_loop.h,
// hofa/lanes.h).
#include "codegen/emitter.h"

#include <hofa/sampled_loop.h>  // header-only: the loop's operation count

namespace hofa::codegen {

// The lane forms: the families' functions in the lanes dialect.
void LaneFamily::lane_functions() {
  LaneFamily lanes = *this;
  lanes.dialect_.lanes = true;
  if (lane_plant()) {
    PlantFamily(lanes).plant();
    PlantFamily(lanes).plant_parts();
  }
  if (lane_law()) LawFamily(lanes).exact_law();
}

// The sampled closed loop under the exact law: detail::sampled_loop (runtime/include/hofa/
// sampled_loop.h, embedded in the header) at this law's fixed sizes, so that the law, the
// plant's RK4 stages, the references and the linear loops compile together and overlap.
void LaneFamily::sampled_run() {
  const int operations = operations_of("exact_law") + operations_of("reference_jets") +
                         detail::sampled_loop_operations(layout(), model_.n() * m()) +
                         3 * operations_of("plant") + operations_of("plant_parts") +
                         detail::plant_step_operations(model_.n() * m(), model_.r());
  const bool saturable = operations_of("saturated_law") > 0;
  const std::string allocated =  // where the effects give u_z1 a range, they limit the inputs
      ns_ + "::allocated_law(s, r, parameters, gain_values, Eigen::Map<const Uz1>(effects.uz1_lower),\n"
            "          Eigen::Map<const Uz1>(effects.uz1_upper), Eigen::Map<const Input>(effects.input_lower),\n"
            "          Eigen::Map<const Input>(effects.input_upper), margin, guard_activations, &authority);\n"
            "      count_authority(authority)";
  const bool observer = observer_.design != nullptr, rejecting = observer_.rejecting != nullptr;
  const bool integral = integral_action();
  const std::string columns = integral ? "kReferenceColumns" : "kReferenceJets";
  code_ << "\nnamespace detail {\n"
        << "// The exact law's closed loop as the System of detail::sampled_loop, at this law's sizes: the\n"
        << "// law's parameters, the plant's from the effects"
        << (saturable ? ", and the allocated law where the effects give u_z1 a range" : "") << ".\n"
        << "struct ExactLoop {\n"
        << "  using Real = double;\n"
        << "  using State = " << ns_ << "::State;\n"
        << "  using Input = " << ns_ << "::Input;\n"
        << "  using PlantParts = " << ns_ << "::PlantParts;\n"
        << "  using ReferenceJets = " << ns_ << "::ReferenceJets;\n"
        << "  using Window = Eigen::Matrix<double, kOutputs, 4>;\n"
        << "  using LinearState = OutputJets;\n"
        << "  using Coordinates = Eigen::Matrix<double, kCoordinates, 1>;\n"
        << "  using Estimate = " << (observer ? ns_ + "::Estimate" : "State") << ";\n"
        << "  const Parameters& parameters;\n"
        << "  const Gains& gain_values;\n"
        << "  double margin;\n"
        << "  int* guard_activations;\n"
        << "  const hofa_loop_effects& effects;\n"
        << "  Parameters plant_parameters;\n"
        << (integral ? "  ErrorIntegrals<double> integrals;  // of the loops with integral action\n" : "")
        << "  static constexpr int state_size() { return kStateSize; }\n"
        << "  static constexpr int coordinates() { return kCoordinates; }\n"
        << "  static constexpr int inputs() { return kInputs; }\n"
        << "  static constexpr int reference_jets() { return " << columns << "; }\n"
        << "  static constexpr int disturbances() { return " << (observer ? "kDisturbances" : "0") << "; }\n"
        << "  static constexpr GainsLayout layout() { return {kOutputs, kOutputDegrees, kNumeratorTerms}; }\n"
        << "  const double* gains() const { return gain_values.data(); }\n"
        << "  void reference(double t, ReferenceJets& r) const { r = " << ns_ << "::reference_jets(t); }\n";
  if (integral) {  // the sample's integrals, then the law at them
    code_ << "  void input(double t, const State& s, const double* d, const ReferenceJets& r, Input& u) {\n"
          << "    integrals.sample(t, kIntegralAction, kOutputs, kCoordinates, kOutputMap, s, r);\n"
          << "    ReferenceJets with = r;\n"
          << "    integrals.into(with, kReferenceJets);\n"
          << "    law_input(s, d, with, u);\n"
          << "    integrals.limited(0, u, kInputs, effects.input_lower, effects.input_upper);\n"
          << "  }\n"
          << "  // The input at the integrals the reference holds.\n"
          << "  void law_input(const State& s, " << (rejecting ? "" : "[[maybe_unused]] ")
          << "const double* d, const ReferenceJets& r, Input& u) const {\n";
  } else {
    code_ << "  void input(double, const State& s, " << (rejecting ? "" : "[[maybe_unused]] ")
          << "const double* d, const ReferenceJets& r, Input& u) const {\n";
  }
  if (saturable) code_ << "    int authority = HOFA_ALLOCATION_FEASIBLE;\n";
  if (rejecting) {
    code_ << "    if (d != nullptr) {  // the observer's estimate of the disturbances, cancelled\n";
    if (saturable) {  // but not while u_z1 is held: the saturated law, which cancels nothing
      code_ << "      if (effects.uz1_lower != nullptr &&\n"
            << "          detail::outside(" << ns_ << "::leftover_law(s, r, parameters, gain_values, margin), effects.uz1_lower,\n"
            << "                          effects.uz1_upper)) {\n"
            << "        u = " << allocated << ";\n"
            << "        return;\n"
            << "      }\n";
    }
    code_ << "      u = " << ns_ << "::rejecting_law(s, r, parameters, gain_values, Eigen::Map<const Disturbances>(d), margin,\n"
          << "                        guard_activations);\n";
    if (saturable) {  // its input clipped at the plant: every loop without authority
      code_ << "      if (effects.input_lower != nullptr && detail::outside(u, effects.input_lower, effects.input_upper)) {\n"
            << "        count_authority(HOFA_ALLOCATION_CLIPPED);\n"
            << "      }\n";
    }
    code_ << "      return;\n"
          << "    }\n";
  }
  if (saturable) {
    code_ << "    if (effects.uz1_lower != nullptr) {\n"
          << "      u = " << allocated << ";\n"
          << "      return;\n"
          << "    }\n";
  }
  code_ << "    u = " << ns_ << "::exact_law(s, r, parameters, gain_values, margin, guard_activations);\n"
        << "  }\n";
  if (saturable) {
    code_ << "  // The sample's loss of authority (allocated_law; 3 where the plant cuts the rejecting law's\n"
          << "  // input), counted where the effects count it.\n"
          << "  void count_authority(int authority) const {\n"
          << "    long* const counts = effects.allocation_samples;\n"
          << "    if (authority > 0 && counts != nullptr) ++counts[authority - 1];\n"
          << "  }\n";
  }
  code_
        << "  void plant(const State& s, const Input& u, State& ds) const { ds = " << ns_
        << "::plant(s, u, plant_parameters); }\n"
        << "  void plant_parts(const State& s, PlantParts& p) const { p = " << ns_
        << "::plant_parts(s, plant_parameters); }\n";
  if (observer) {
    code_ << "  void observe(const Coordinates& q, const Input& u, double h, Estimate& e) const {\n"
          << "    e = " << ns_ << "::observer_step(e, q, u, parameters, h);\n"
          << "  }\n";
  } else {  // estimator 2 needs an observer: the estimate becomes NaN, which the bound test reports
    code_ << "  void observe(const Coordinates&, const Input&, double, Estimate& e) const {\n"
          << "    e.setConstant(std::nan(\"\"));\n"
          << "  }\n";
  }
  code_ << "};\n\n";
  lane_system();
  code_ << "}  // namespace detail\n";
  const std::string body =
      "  const hofa_loop_effects none{};\n"
      "  const hofa_loop_effects& loop_effects = effects != nullptr ? *effects : none;\n"
      "  detail::ExactLoop loop{parameters, gains, margin, guard_activations, loop_effects,\n"
      "                         loop_effects.plant_parameters != nullptr\n"
      "                             ? Parameters(Eigen::Map<const Parameters>(loop_effects.plant_parameters))\n"
      "                             : parameters" + std::string(integral ? ", {}" : "") + "};\n"
      "  return detail::sampled_loop(loop, initial_state, samples, h, limit, loop_effects, linear_step,\n"
      "                              linear_state, {samples + 1, states, inputs, references, linear_outputs});\n";
  emitted("sampled_run", operations,
          "// The sampled closed loop under the exact law (law_abi.h): detail::sampled_loop at this law's\n"
          "// sizes, with the effects (NULL: none). Operations are per sample at one plant step a sample:\n"
          "// the law's, the references', the loop's own (detail::sampled_loop_operations), and the plant\n"
          "// step's: three evaluations of the plant, one of plant_parts and detail::plant_step_operations.\n",
          body);
  const std::string lanes_body =
      "  detail::ExactLanes loop{parameters, gains, margin, guard_activations, effects, {}, {}, {}, {}" +
      std::string(integral ? ", {}" : "") + "};\n"
      "  LaneState start;\n"
      "  for (int l = 0; l < HOFA_LAW_LANES; ++l) {\n"
      "    for (int i = 0; i < kStateSize; ++i) start[i].v[l] = initial_states[l * kStateSize + i];\n"
      "    const double* own = effects[l].plant_parameters != nullptr ? effects[l].plant_parameters : parameters.data();\n"
      "    for (int i = 0; i < kParameters; ++i) loop.plant_parameters[i].v[l] = own[i];\n"
      "  }\n"
      "  const detail::SampledSummary summary{kOutputMap, steady_squares, finite};\n"
      "  detail::sampled_loop(loop, start, samples, h, limit, effects, nullptr, nullptr, nullptr, &summary, finished);\n"
      "  loop.restore_retired();\n";
  emitted("sampled_lanes", operations,
          "// sampled_run for HOFA_LAW_LANES trials side by side, keeping what a sweep reads of each (law_abi.h):\n"
          "// detail::sampled_loop over detail::Lanes, each lane with its effects (effects + l, none NULL) and\n"
          "// its own step control, into a detail::SampledSummary. Operations are sampled_run's, a lane.\n",
          lanes_body);
}

// ExactLanes: ExactLoop's system over the lanes of sampled_lanes. The plant and the exact law
// compute in the lanes where they have a lane form; the other laws (saturated, rejecting) and the
// observer run lane by lane through ExactLoop.
void LaneFamily::lane_system() {
  const std::string lanes = "HOFA_LAW_LANES";
  const bool integral = integral_action();
  code_ << "// ExactLoop over the lanes of sampled_lanes: the plant and the exact law computed in the lanes"
        << (lane_plant() && lane_law() ? "" : " where they\n// have a lane form") << ", the other laws and the observer"
        << " lane by lane through ExactLoop.\n"
        << "struct ExactLanes {\n"
        << "  using Real = LaneReal;\n"
        << "  using State = LaneState;\n"
        << "  using Input = LaneInput;\n"
        << "  using PlantParts = LanePlantParts;\n"
        << "  using ReferenceJets = " << ns_ << "::ReferenceJets;\n"
        << "  using Window = Eigen::Matrix<double, kOutputs, 4>;\n"
        << "  using LinearState = LaneMatrix<LaneReal, kOutputJets>;\n"
        << "  using Coordinates = LaneMatrix<LaneReal, kCoordinates>;\n"
        << "  using Estimate = LaneMatrix<LaneReal, ExactLoop::Estimate::RowsAtCompileTime>;\n"
        << "  const Parameters& parameters;\n"
        << "  const Gains& gain_values;\n"
        << "  double margin;\n"
        << "  int* guard_activations;  // " << lanes << " counters, or NULL\n"
        << "  const hofa_loop_effects* effects;  // " << lanes << "\n"
        << "  LaneParameters plant_parameters;\n"
        << "  bool retired[" << lanes << "];\n"
        << "  int retired_activations[" << lanes << "];\n"
        << "  long retired_authority[" << lanes << "][3];\n"
        << (integral ? "  ErrorIntegrals<LaneReal> integrals;  // each lane's\n" : "")
        << "  static constexpr int state_size() { return kStateSize; }\n"
        << "  static constexpr int coordinates() { return kCoordinates; }\n"
        << "  static constexpr int inputs() { return kInputs; }\n"
        << "  static constexpr int reference_jets() { return ExactLoop::reference_jets(); }\n"
        << "  static constexpr int disturbances() { return ExactLoop::disturbances(); }\n"
        << "  static constexpr GainsLayout layout() { return ExactLoop::layout(); }\n"
        << "  const double* gains() const { return gain_values.data(); }\n"
        << "  void reference(double t, ReferenceJets& r) const { r = " << ns_ << "::reference_jets(t); }\n"
        << "  // Lane l as the scalar loop's system.\n"
        << "  ExactLoop scalar(int l) const {\n"
        << "    Parameters own;\n"
        << "    for (int i = 0; i < kParameters; ++i) own[i] = plant_parameters[i].v[l];\n"
        << "    return ExactLoop{parameters, gain_values, margin, guard_activations != nullptr ? guard_activations + l : nullptr,\n"
        << "                     effects[l], own" << (integral ? ", {}" : "") << "};\n"
        << "  }\n";
  if (integral) {
    code_ << "  void input(double t, const State& s, const Real* d, const ReferenceJets& r, Input& u) {\n"
          << "    integrals.sample(t, kIntegralAction, kOutputs, kCoordinates, kOutputMap, s, r);\n";
  } else {
    code_ << "  void input(double t, const State& s, const Real* d, const ReferenceJets& r, Input& u) const {\n";
  }
  if (lane_law()) {
    code_ << "    if (d == nullptr && effects[0].uz1_lower == nullptr) {\n"
          << "      u = " << ns_ << "::exact_law_lanes(s, r, parameters, gain_values, margin, guard_activations);\n"
          << "      return;\n"
          << "    }\n";
  }
  code_ << "    for (int l = 0; l < " << lanes << "; ++l) {\n"
        << "      ExactLoop::State state;\n"
        << "      ExactLoop::Input input;\n"
        << "      ExactLoop::Estimate estimated = ExactLoop::Estimate::Zero();\n"
        << "      for (int i = 0; i < kStateSize; ++i) state[i] = s[i].v[l];\n"
        << "      for (int i = 0; i < ExactLoop::disturbances(); ++i) estimated[i] = d != nullptr ? d[i].v[l] : 0.0;\n"
        << (integral ? "      ReferenceJets with = r;\n"
                       "      integrals.into(with, kReferenceJets, l);\n"
                       "      scalar(l).law_input(state, d != nullptr ? estimated.data() : nullptr, with, input);\n"
                       "      integrals.limited(l, input, kInputs, effects[l].input_lower, effects[l].input_upper);\n"
                     : "      scalar(l).input(t, state, d != nullptr ? estimated.data() : nullptr, r, input);\n")
        << "      for (int i = 0; i < kInputs; ++i) u[i].v[l] = input[i];\n"
        << "    }\n"
        << "  }\n"
        << "  void plant(const State& s, const Input& u, State& ds) const {\n";
  if (lane_plant()) {
    code_ << "    ds = " << ns_ << "::plant_lanes(s, u, plant_parameters);\n";
  } else {
    code_ << "    for (int l = 0; l < " << lanes << "; ++l) {\n"
          << "      ExactLoop::State state, derivative;\n"
          << "      ExactLoop::Input input;\n"
          << "      for (int i = 0; i < kStateSize; ++i) state[i] = s[i].v[l];\n"
          << "      for (int i = 0; i < kInputs; ++i) input[i] = u[i].v[l];\n"
          << "      scalar(l).plant(state, input, derivative);\n"
          << "      for (int i = 0; i < kStateSize; ++i) ds[i].v[l] = derivative[i];\n"
          << "    }\n";
  }
  code_ << "  }\n"
        << "  void plant_parts(const State& s, PlantParts& p) const {\n";
  if (lane_plant()) {
    code_ << "    p = " << ns_ << "::plant_parts_lanes(s, plant_parameters);\n";
  } else {
    code_ << "    for (int l = 0; l < " << lanes << "; ++l) {\n"
          << "      ExactLoop::State state;\n"
          << "      ExactLoop::PlantParts parts;\n"
          << "      for (int i = 0; i < kStateSize; ++i) state[i] = s[i].v[l];\n"
          << "      scalar(l).plant_parts(state, parts);\n"
          << "      for (int i = 0; i < parts.size(); ++i) p.data()[i].v[l] = parts.data()[i];\n"
          << "    }\n";
  }
  code_ << "  }\n"
        << "  void observe(const Coordinates& q, const Input& u, double h, Estimate& e) const {\n"
        << "    for (int l = 0; l < " << lanes << "; ++l) {\n"
        << "      ExactLoop::Coordinates measured;\n"
        << "      ExactLoop::Input input;\n"
        << "      ExactLoop::Estimate estimate;\n"
        << "      for (int i = 0; i < kCoordinates; ++i) measured[i] = q[i].v[l];\n"
        << "      for (int i = 0; i < kInputs; ++i) input[i] = u[i].v[l];\n"
        << "      for (int i = 0; i < estimate.size(); ++i) estimate[i] = e[i].v[l];\n"
        << "      scalar(l).observe(measured, input, h, estimate);\n"
        << "      for (int i = 0; i < estimate.size(); ++i) e[i].v[l] = estimate[i];\n"
        << "    }\n"
        << "  }\n"
        << "  // A lane that diverged: its counts of clips and of lost authority stand as they were then.\n"
        << "  void retire(int l) {\n"
        << "    retired[l] = true;\n"
        << "    if (guard_activations != nullptr) retired_activations[l] = guard_activations[l];\n"
        << "    for (int i = 0; i < 3 && effects[l].allocation_samples != nullptr; ++i) {\n"
        << "      retired_authority[l][i] = effects[l].allocation_samples[i];\n"
        << "    }\n"
        << "  }\n"
        << "  void restore_retired() const {\n"
        << "    for (int l = 0; l < " << lanes << "; ++l) {\n"
        << "      if (retired[l] && guard_activations != nullptr) guard_activations[l] = retired_activations[l];\n"
        << "      for (int i = 0; i < 3 && retired[l] && effects[l].allocation_samples != nullptr; ++i) {\n"
        << "        effects[l].allocation_samples[i] = retired_authority[l][i];\n"
        << "      }\n"
        << "    }\n"
        << "  }\n"
        << "};\n";
}

}  // namespace hofa::codegen
