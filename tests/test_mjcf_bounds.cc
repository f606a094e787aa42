// Untrusted MJCF bundles (SECURITY.md, "An MJCF model"): what a spec's `mujoco` section names
// cannot take hofa down. hofa's reading of the files refuses each hostile bundle with a placed
// error (hofa check --plant mujoco, a process that ends with status 1); and MuJoCo's load, in a
// child process, ends in an error where hofa's reading is turned off (the plant in this
// process, which goes on). The hostile files are made here, in a temporary directory.
#include <gtest/gtest.h>

#include <thread>
#include <hofa/error.h>
#include <hofa/mujoco_plant.h>
#include <sys/stat.h>

#include <string>

#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kModels = fs::path(HOFA_SOURCE_DIR) / "models";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

// The planar quadrotor's MJCF model with `from` replaced by `to`.
std::string quadrotor_with(const std::string& from, const std::string& to) {
  return replaced(slurp(kModels / "planar_quadrotor.xml"), from, to);
}

// A directory with the planar quadrotor's spec as bad.yaml beside `model` as
// planar_quadrotor.xml, and a cache.
fs::path bundle(const std::string& name, const std::string& model) {
  const fs::path dir = fresh_directory(name);
  write_file(dir / "bad.yaml", slurp(kModels / "planar_quadrotor.yaml"));
  write_file(dir / "planar_quadrotor.xml", model);
  fs::create_directory(dir / "cache");
  return dir;
}

std::string cache(const fs::path& dir) { return "HOFA_CACHE_DIR='" + (dir / "cache").string() + "'"; }

// `hofa check --plant mujoco` of the bundle in `dir`: refused with exactly `message`.
void refused(const fs::path& dir, const std::string& message, const std::string& command = "check bad.yaml --plant mujoco") {
  const hofa_test::Run run = run_hofa(command, dir, cache(dir));
  EXPECT_EQ(run.status, 1) << run.err;  // an error, not a signal (-1)
  EXPECT_EQ(run.err, message);
  EXPECT_EQ(run.out, "");
}

// include1.xml ... include<count>.xml, each including the next; the last holds `last`.
void include_chain(const fs::path& dir, int count, const std::string& last = "<mujoco/>") {
  for (int k = 1; k <= count; ++k) {
    const std::string next = "<include file=\"include" + std::to_string(k + 1) + ".xml\"/>";
    write_file(dir / ("include" + std::to_string(k) + ".xml"), k < count ? "<mujoco>" + next + "</mujoco>" : last);
  }
}

// `depth` bodies nested in one another.
std::string nested_bodies(int depth, const std::string& inside = "") {
  std::string xml;
  for (int k = 0; k < depth; ++k) xml += "<body>";
  xml += inside;
  for (int k = 0; k < depth; ++k) xml += "</body>";
  return xml;
}

const char kObjOutOfRange[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";  // 34 bytes: vertex 9 of 3

const std::string kMeshed = quadrotor_with("<worldbody>", "<asset><mesh name=\"m\" file=\"m.obj\"/></asset><worldbody>");

}  // namespace

TEST(MjcfBounds, AChainOfIncludesIsRefusedBeforeMuJoCoReadsIt) {
  const fs::path dir = bundle("mjcf_includes", quadrotor_with("<worldbody>", "<include file=\"include1.xml\"/><worldbody>"));
  include_chain(dir, 5000);
  refused(dir, "bad.yaml:29:10: error: the include 'include10.xml' of the MJCF model 'planar_quadrotor.xml' includes "
               "'include11.xml' more than 10 files deep (an include in an included file counts one deeper)\n");
  // 101 includes side by side: too many.
  std::string side_by_side;
  for (int k = 0; k < 101; ++k) side_by_side += "<include file=\"empty.xml\"/>";
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("<worldbody>", side_by_side + "<worldbody>"));
  refused(dir, "bad.yaml:29:10: error: the MJCF model 'planar_quadrotor.xml' has more than 100 includes\n");
  fs::remove_all(dir);
}

TEST(MjcfBounds, BodiesNestedAcrossIncludesAreRefused) {
  // 60 bodies in the model, the include inside them 60 more: 123 elements deep with the
  // mujoco, worldbody and frame elements, each file alone within 100.
  const fs::path dir = bundle("mjcf_nesting", quadrotor_with("<body name=\"frame\">", nested_bodies(60, "<include file=\"more.xml\"/>") +
                                                                                      "<body name=\"frame\">"));
  write_file(dir / "more.xml", "<mujoco>" + nested_bodies(60) + "</mujoco>");
  refused(dir, "bad.yaml:29:10: error: the include 'more.xml' of the MJCF model 'planar_quadrotor.xml' nests elements "
               "more than 100 deep (<body>, across the includes)\n");
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("<body name=\"frame\">", nested_bodies(5000) + "<body name=\"frame\">"));
  refused(dir, "bad.yaml:29:10: error: the MJCF model 'planar_quadrotor.xml' nests elements more than 100 deep "
               "(<body>, across the includes)\n");
  fs::remove_all(dir);
}

TEST(MjcfBounds, AnObjFaceBeyondItsVerticesIsRefused) {
  const fs::path dir = bundle("mjcf_obj", kMeshed);
  write_file(dir / "m.obj", kObjOutOfRange);
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' has a face on line 4 "
               "that names a vertex it does not have (it has 3 vertices, 0 texture coordinates, 0 normals; once it "
               "has any, every corner names one)\n");
  // A negative index counts back from the last vertex so far; a normal is needed once there are any.
  write_file(dir / "m.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n");
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' has a face on line 3 "
               "that names a vertex it does not have (it has 3 vertices, 0 texture coordinates, 0 normals; once it "
               "has any, every corner names one)\n");
  write_file(dir / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3\n");
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' has a face on line 5 "
               "that names a normal it does not have (it has 3 vertices, 0 texture coordinates, 1 normals; once it "
               "has any, every corner names one)\n");
  fs::remove_all(dir);
}

TEST(MjcfBounds, HugeHeightFieldsAndTexturesAreRefused) {
  const fs::path dir = bundle("mjcf_sizes", quadrotor_with("<worldbody>", "<asset><hfield name=\"h\" nrow=\"30000\" ncol=\"30000\" "
                                                                          "size=\"1 1 1 1\"/></asset><worldbody>"));
  refused(dir, "bad.yaml:29:10: error: the MJCF model 'planar_quadrotor.xml' has a height field of 9e+08 rows x columns, "
               "more than 1e+07\n");
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("<worldbody>", "<asset><texture name=\"t\" type=\"cube\" builtin=\"checker\" "
                                                                         "width=\"2000\" height=\"2000\"/></asset><worldbody>"));
  refused(dir, "bad.yaml:29:10: error: the MJCF model 'planar_quadrotor.xml' has a texture of 2.4e+07 pixels, more than 1e+07\n");
  // A PNG's header that claims 30000 x 30000 pixels.
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("<worldbody>", "<compiler texturedir=\"textures\"/><asset><texture "
                                                                         "name=\"t\" type=\"2d\" file=\"t.png\"/></asset><worldbody>"));
  fs::create_directory(dir / "textures");
  write_file(dir / "textures/t.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x75\x30\0\0\x75\x30\x08\x02\0\0\0", 29));
  refused(dir, "bad.yaml:29:10: error: the texture 'textures/t.png' of the MJCF model 'planar_quadrotor.xml' has a texture "
               "of 9e+08 pixels, more than 1e+07\n");
  fs::remove_all(dir);
}

TEST(MjcfBounds, DevicesAndFifosAreRefusedWithoutBlocking) {
  const fs::path dir = bundle("mjcf_devices", kMeshed);
  fs::create_symlink("/dev/zero", dir / "m.obj");
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a character device, "
               "not a regular file\n");
  // The file's name with character references, as tinyxml2 decodes them for MuJoCo.
  write_file(dir / "planar_quadrotor.xml", replaced(kMeshed, "file=\"m.obj\"", "file=\"&#109;&#x2e;obj\""));
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a character device, "
               "not a regular file\n");
  write_file(dir / "planar_quadrotor.xml", kMeshed);
  fs::remove(dir / "m.obj");
  ASSERT_EQ(::mkfifo((dir / "m.obj").c_str(), 0600), 0);
  refused(dir, "bad.yaml:29:10: error: the mesh 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a FIFO, not a regular file\n");
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("<worldbody>", "<include file=\"m.obj\"/><worldbody>"));
  refused(dir, "bad.yaml:29:10: error: the include 'm.obj' of the MJCF model 'planar_quadrotor.xml' is a FIFO, not a regular file\n");
  fs::remove_all(dir);
}

TEST(MjcfBounds, ATimestepThatAsksForHoursIsRefusedBeforeFlying) {
  const fs::path dir = bundle("mjcf_timestep", quadrotor_with("timestep=\"0.001\"", "timestep=\"1e-8\""));
  refused(dir, "bad.yaml:29:10: error: the MJCF model's timestep (1e-08 s) asks for 100000 MuJoCo steps a sample of "
               "0.001 s, more than 10000 (a larger timestep, or a lower --rate)\n", "sim bad.yaml --plant mujoco");
  write_file(dir / "planar_quadrotor.xml", quadrotor_with("timestep=\"0.001\"", "timestep=\"1e-5\""));
  refused(dir, "bad.yaml:29:10: error: the MJCF model's timestep (1e-05 s) asks for 1.5e+08 MuJoCo steps a run of 1500 s "
               "at 1000 Hz (100 a sample), more than 1e+08 (a larger timestep, or a lower --rate)\n",
          "sim bad.yaml --plant mujoco --duration 1500");
  fs::remove_all(dir);
}

// The MJCF file's name reaches the terminal as printable text only: in hofa check's line and in
// an error.
TEST(MjcfBounds, TheModelsNameReachesTheTerminalPrintable) {
  const std::string name = "quad\x1b]0;owned\x07\x1b[2J.xml";
  const fs::path dir = bundle("mjcf_name", slurp(kModels / "planar_quadrotor.xml"));
  fs::rename(dir / "planar_quadrotor.xml", dir / name);
  write_file(dir / "bad.yaml", replaced(slurp(kModels / "planar_quadrotor.yaml"), "model: planar_quadrotor.xml",
                                        "model: \"quad\\e]0;owned\\a\\e[2J.xml\""));
  const hofa_test::Run check = run_hofa("check bad.yaml --plant mujoco", dir, cache(dir));
  ASSERT_EQ(check.status, 0) << check.err;
  EXPECT_EQ(check.out.rfind("planar_quadrotor against the MJCF model quad?]0;owned??[2J.xml at 2000 random states", 0), 0u)
      << check.out;
  EXPECT_EQ(check.err.find('\x1b'), std::string::npos);
  const hofa_test::Run sim = run_hofa("sim bad.yaml --plant mujoco --duration 0.1", dir, cache(dir));
  ASSERT_EQ(sim.status, 0) << sim.err;
  EXPECT_NE(sim.out.find("the MJCF model quad?]0;owned??[2J.xml by MuJoCo"), std::string::npos) << sim.out;
  EXPECT_EQ(sim.out.find('\x1b'), std::string::npos);
  write_file(dir / "bad.yaml", replaced(slurp(dir / "bad.yaml"), "theta: pitch}", "theta: pitc}"));
  refused(dir, "bad.yaml:30:48: error: 'pitc' is not a joint of quad?]0;owned??[2J.xml (slide_x, slide_z, pitch)\n");
  fs::remove_all(dir);
}

// ---- MuJoCo's load in the child, hofa's reading of the files turned off ----

namespace {

// The plant of `file` in `dir`, loaded without hofa's reading of the files (30 s, 256 MiB):
// the hofa::Error it throws, or "" where it loads.
std::string child_error(const fs::path& dir, const std::string& file, double seconds = 30) {
  hofa::MjcfLimits limits;
  limits.read_files_first = false;
  limits.seconds = seconds;
  limits.megabytes = 256;
  try {
    hofa::MujocoPlant plant((dir / file).string(), limits);
  } catch (const hofa::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MjcfBounds, MuJoCoLoadsTheShippedModelsInTheChild) {
  for (const std::string model : {"planar_quadrotor.xml", "two_link_arm.xml", "quadrotor_6dof_rigid.xml"}) {
    EXPECT_EQ(child_error(kModels, model), "") << model;
  }
  hofa::MujocoPlant plant((kModels / "planar_quadrotor.xml").string());
  EXPECT_EQ(plant.joints(), (std::vector<std::string>{"slide_x", "slide_z", "pitch"}));
  EXPECT_EQ(plant.actuators(), (std::vector<std::string>{"rotor1", "rotor2"}));
}

TEST(MjcfBounds, MuJoCosCrashOnAChainOfIncludesEndsTheChildOnly) {
  const fs::path dir = fresh_directory("mjcf_child_includes");
  write_file(dir / "model.xml", "<mujoco><include file=\"include1.xml\"/></mujoco>");
  include_chain(dir, 5000);
  const std::string model = (dir / "model.xml").string();
  EXPECT_EQ(child_error(dir, "model.xml"), model + ": error: loading the MJCF model '" + model + "' crashed (SIGSEGV)");
  fs::remove_all(dir);
}

TEST(MjcfBounds, MuJoCosMemoryAndTimeAreBoundedInTheChild) {
  const fs::path dir = fresh_directory("mjcf_child_bounds");
  const std::string model = (dir / "model.xml").string();
  // A height field of 30000 x 30000 floats (3.6 GB).
  write_file(dir / "model.xml", "<mujoco><asset><hfield name=\"h\" nrow=\"30000\" ncol=\"30000\" size=\"1 1 1 1\"/></asset></mujoco>");
  EXPECT_EQ(child_error(dir, "model.xml"), model + ": error: loading the MJCF model '" + model + "' needs more than 256 MiB");
  // An OBJ mesh that is /dev/zero: one line that never ends.
  write_file(dir / "model.xml", "<mujoco><asset><mesh name=\"m\" file=\"m.obj\"/></asset></mujoco>");
  fs::create_symlink("/dev/zero", dir / "m.obj");
  EXPECT_EQ(child_error(dir, "model.xml"), model + ": error: loading the MJCF model '" + model + "' needs more than 256 MiB");
  // A FIFO that no one writes: the open blocks until the time is up.
  fs::remove(dir / "m.obj");
  ASSERT_EQ(::mkfifo((dir / "m.obj").c_str(), 0600), 0);
  EXPECT_EQ(child_error(dir, "model.xml", 0.5), model + ": error: loading the MJCF model '" + model + "' took more than 0.5 s");
  fs::remove_all(dir);
}

// The flights' time in MuJoCo is bounded: a plant with 0.01 s flies until an error says so.
TEST(MjcfBounds, TheFlightsTimeInMuJoCoIsBounded) {
  hofa::MjcfLimits limits;
  limits.flight_seconds = 0.01;
  const std::string model = (kModels / "planar_quadrotor.xml").string();
  hofa::MujocoPlant plant(model, limits);
  plant.map({{0, 1, 0}, {1, 1, 0}, {2, 1, 0}}, [](const double*, const double*, double* controls) {
    controls[0] = controls[1] = 2.45;  // hover
  });
  std::string message;
  double state[6] = {0, 0, 0, 0, 0, 0};
  try {
    for (long k = 0; k < 100000000; ++k) plant.advance(nullptr, 0.001, state);
  } catch (const hofa::Error& e) {
    message = e.what();
  }
  EXPECT_EQ(message, model + ": error: flying the MJCF model '" + model + "' in MuJoCo took more than 0.01 s");
  // A fresh plant (a run's own) counts its time from 0, and copies share no data: two flown on
  // two threads at once from other states each fly as a third does alone, to the bit.
  const std::shared_ptr<hofa::ExternalPlant> first = plant.fresh(), second = plant.fresh(), alone = plant.fresh();
  ASSERT_NE(first, nullptr);
  const auto fly = [](hofa::ExternalPlant& p, double offset) {
    std::vector<double> s{0.1 + offset, 0.2, 0.3 - offset, 0.4, 0.5 * offset, 0.6};
    for (int k = 0; k < 300; ++k) p.advance(nullptr, 0.001, s.data());  // within the 0.01 s each
    return s;
  };
  std::vector<double> a, b;
  std::thread one([&] { a = fly(*first, 0.0); }), other([&] { b = fly(*second, 1.0); });
  one.join(), other.join();
  EXPECT_EQ(a, fly(*alone, 0.0));
  EXPECT_EQ(b, fly(*alone, 1.0));
  EXPECT_NE(a, b);
  EXPECT_THROW(
      for (long k = 0; k < 100000000; ++k) first->advance(nullptr, 0.001, a.data()), hofa::PlantError);
  try {
    (void)plant.steps_per_sample(20);
    ADD_FAILURE() << "20 s a sample";
  } catch (const hofa::Error& e) {
    EXPECT_EQ(e.message(), "the MJCF model's timestep (0.001 s) asks for 20000 MuJoCo steps a sample of 20 s, more than "
                           "10000 (a larger timestep, or a lower --rate)");
  }
}
