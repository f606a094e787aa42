// The MuJoCo plant of a build without MuJoCo: every use says what is missing.
#include "hofa/base/error.h"
#include "hofa/plants/mujoco_plant.h"

namespace hofa {

struct MujocoPlant::Model {};

MujocoPlant::MujocoPlant(const std::string& path, const MjcfLimits&) {
  throw Error({path, 0, 0}, "this hofa was built without MuJoCo: install libmujoco-dev (scripts/setup.sh does) and build again");
}
MujocoPlant::MujocoPlant(std::unique_ptr<Model> model) : model_(std::move(model)) {}
MujocoPlant::~MujocoPlant() = default;
std::shared_ptr<ExternalPlant> MujocoPlant::fresh() const { return nullptr; }
std::vector<std::string> MujocoPlant::joints() const { return {}; }
std::vector<std::string> MujocoPlant::actuators() const { return {}; }
MujocoPlant::JointKind MujocoPlant::kind(int) const { return JointKind::kBall; }
int MujocoPlant::degrees_of_freedom() const { return 0; }
const std::string& MujocoPlant::warnings() const {
  static const std::string none;
  return none;
}
std::string MujocoPlant::unsupported() const { return {}; }
const std::vector<std::string>& MujocoPlant::files() const {
  static const std::vector<std::string> none;
  return none;
}
double MujocoPlant::timestep() const { return 0; }
int MujocoPlant::steps_per_sample(double) const { return 0; }
void MujocoPlant::map(std::vector<Coordinate>, Mixer, bool) {}
void MujocoPlant::mix(const double*, const double*, double*) const {}
bool MujocoPlant::affine() const { return false; }
std::vector<std::pair<double, double>> MujocoPlant::flight_range() const { return {}; }
bool MujocoPlant::accelerations(const double*, const double*, double*) { return false; }
int MujocoPlant::bad_control() const { return -1; }
std::vector<std::pair<double, double>> MujocoPlant::control_ranges() const { return {}; }
std::vector<bool> MujocoPlant::clamping() const { return {}; }
std::vector<std::string> MujocoPlant::hints(const double*, const double*, int) { return {}; }
bool MujocoPlant::actuation(const double*, const double*, double*, bool*) { return false; }
void MujocoPlant::advance(const double*, double, double*) {}
std::vector<std::string> MujocoPlant::contact() const { return {}; }
std::string MujocoPlant::description(double) const { return {}; }

}  // namespace hofa
