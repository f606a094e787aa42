#include "hofa/law.h"

#include <dlfcn.h>

#include "hofa/error.h"

namespace hofa {

Law Law::load(const std::string& shared_object, const std::string& expected_digest,
              const std::string& expected_tool_version, std::shared_ptr<void> name_owner) {
  void* handle = dlopen(shared_object.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) throw Error({shared_object, 0, 0}, std::string("cannot load the compiled law: ") + dlerror());
  // The name is the owner's while the library is loaded: dlopen finds a loaded library by its
  // name first, so a name given to another file while this one is loaded would load this one.
  // A library that stays loaded after dlclose (a C++ unique symbol pins it) keeps its name.
  std::shared_ptr<void> library(handle, [name = shared_object, owner = std::move(name_owner)](void* h) {
    dlclose(h);
    if (void* still = dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD)) {
      dlclose(still);
      if (owner) new std::shared_ptr<void>(owner);  // never released: the name stays taken
    }
  });
  const auto entry = reinterpret_cast<hofa_law_v1_entry_fn>(dlsym(handle, "hofa_law_v1_entry"));
  if (entry == nullptr) throw Error({shared_object, 0, 0}, "not a hofa law: no hofa_law_v1_entry");
  const hofa_law_v1* law = entry();
  if (law == nullptr) throw Error({shared_object, 0, 0}, "not a hofa law: hofa_law_v1_entry returned nothing");
  if (law->abi_version != HOFA_LAW_ABI_VERSION) {
    throw Error({shared_object, 0, 0}, "the law was built for law ABI version " + std::to_string(law->abi_version) +
                                           "; this hofa reads version " + std::to_string(HOFA_LAW_ABI_VERSION) +
                                           " (derive and build it again; hofa sim rebuilds its cache by itself)");
  }
  if (expected_digest != law->spec_digest) {
    throw Error({shared_object, 0, 0}, std::string("the law was built from another spec (digest ") + law->spec_digest +
                                           ", expected " + expected_digest + ")");
  }
  if (expected_tool_version != law->tool_version) {
    throw Error({shared_object, 0, 0}, std::string("the law was built by hofa ") + law->tool_version +
                                           ", expected " + expected_tool_version);
  }
  Law result(*law);
  result.library_ = std::move(library);
  return result;
}

std::vector<std::string> Law::names(const char* const* list, int count) {
  std::vector<std::string> result;
  for (int i = 0; i < count; ++i) result.emplace_back(list[i]);
  return result;
}

// A law built for hofa sim carries no spec values: its caller has them.
void Law::require_defaults() const {
  if (law_->default_gains == nullptr || (law_->parameters > 0 && law_->default_parameters == nullptr)) {
    throw Error({}, std::string("the law of ") + law_->model + " carries no default values (they are given at run time)");
  }
}

Eigen::VectorXd Law::default_parameters() const {
  require_defaults();
  Eigen::VectorXd p(law_->parameters);
  for (int i = 0; i < law_->parameters; ++i) p[i] = law_->default_parameters[i];
  return p;
}

Eigen::VectorXd Law::default_gains() const {
  require_defaults();
  return Eigen::Map<const Eigen::VectorXd>(law_->default_gains, law_->gains);
}

Eigen::MatrixXd Law::reference_jets(double t) const {
  Eigen::MatrixXd r(law_->outputs, law_->reference_jet_count);
  law_->reference_jets(t, r.data());
  return r;
}

Eigen::VectorXd Law::outputs_of(const Eigen::VectorXd& state) const {
  const Eigen::Map<const Eigen::MatrixXd> C(law_->output_map, law_->outputs, law_->coordinates);
  return C * state.head(law_->coordinates);
}

Eigen::VectorXd Law::plant(const Eigen::VectorXd& state, const Eigen::VectorXd& input,
                           const Eigen::VectorXd& parameters) const {
  Eigen::VectorXd derivative(law_->state_size);
  law_->plant(state.data(), input.data(), parameters.data(), derivative.data());
  return derivative;
}

}  // namespace hofa
