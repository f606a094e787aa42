#include "hofa/law/law.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

#include "hofa/base/error.h"

namespace hofa {
namespace {

// Descriptors opened to find a free name, closed once the library is loaded.
struct Spares {
  std::vector<int> descriptors;
  ~Spares() {
    for (const int d : descriptors) ::close(d);
  }
};

// The file a loaded library was loaded from, by handle. A law stays loaded for the life of the
// process (a few hundred kilobytes each): its handle is never reused, so this stays true.
using Identity = std::pair<dev_t, ino_t>;
std::map<void*, Identity>& identities() {
  static auto* loaded = new std::map<void*, Identity>;  // never destroyed: laws may outlive statics
  return *loaded;
}

// The name to dlopen `shared_object` (the file `identity`) by. dlopen finds a loaded library by
// name before it opens anything, and a library keeps every name it was loaded by:
// /proc/self/fd/N, the name of a verified law's descriptor, may still name a law loaded earlier
// whose descriptor N was since closed and given to this file. Such a name is replaced by that of
// a fresh copy of the descriptor until the library it names, if any, is this file (the caller
// holds the loader's lock).
std::string free_name(const std::string& shared_object, const Identity& identity, Spares& spares) {
  static const std::string prefix = "/proc/self/fd/";
  const std::string number = shared_object.rfind(prefix, 0) == 0 ? shared_object.substr(prefix.size()) : "";
  if (number.empty() || number.size() > 9 || number.find_first_not_of("0123456789") != std::string::npos) {
    return shared_object;  // a file's own name
  }
  const int descriptor = std::stoi(number);
  std::string name = shared_object;
  for (int tries = 0;; ++tries) {
    void* taken = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NOLOAD);
    if (taken == nullptr) return name;
    const auto known = identities().find(taken);
    const bool same = known != identities().end() && known->second == identity;
    dlclose(taken);
    if (same) return name;  // this very file, loaded before: dlopen gives it again
    const int copy = tries < 100000 ? ::fcntl(descriptor, F_DUPFD_CLOEXEC, 0) : -1;  // bounded by the descriptors
    if (copy < 0) throw Error({shared_object, 0, 0}, "cannot load the compiled law: no free name for its descriptor");
    spares.descriptors.push_back(copy);
    name = prefix + std::to_string(copy);
  }
}

}  // namespace

Law Law::load(const std::string& shared_object, const std::string& expected_digest,
              const std::string& expected_tool_version) {
  struct stat file {};
  if (::stat(shared_object.c_str(), &file) != 0) {
    throw Error({shared_object, 0, 0}, std::string("cannot load the compiled law: ") + std::strerror(errno));
  }
  const Identity identity{file.st_dev, file.st_ino};
  void* handle = nullptr;
  {
    static std::mutex loading;  // one free name at a time
    const std::lock_guard<std::mutex> lock(loading);
    Spares spares;
    handle = dlopen(free_name(shared_object, identity, spares).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle != nullptr) identities()[handle] = identity;
  }
  if (handle == nullptr) throw Error({shared_object, 0, 0}, std::string("cannot load the compiled law: ") + dlerror());
  std::shared_ptr<void> library(handle, [](void*) {});  // never closed (identities())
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
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(law_->outputs, reference_columns());
  reference_jets(t, r.data());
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
