// What hofa writes, and what it never replaces (SECURITY.md, "Where hofa writes"): hofa derive
// replaces only a directory it wrote; no output is an input of its command or another of its
// outputs; a file being written is private until it is whole; the law cache's key knows the
// compiler and the processor, and an object built for another machine is rebuilt.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <tuple>
#include <vector>

#include <hofa/error.h>
#include <hofa/output_file.h>

#include "cli/law_cache.h"
#include "cli_runner.h"

namespace fs = std::filesystem;
using hofa_test::fresh_directory;
using hofa_test::run_hofa;
using hofa_test::seed_with;
using hofa_test::slurp;
using hofa_test::write_file;

namespace {

const fs::path kSource = HOFA_SOURCE_DIR;

class Outputs : public ::testing::Test {
 protected:
  void SetUp() override { dir = fresh_directory(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir); }

  // Runs hofa with the test's own law cache.
  hofa_test::Run hofa(const std::string& arguments, const std::string& environment = "") {
    return run_hofa(arguments, dir, "HOFA_CACHE_DIR='" + (dir / "cache").string() + "' " + environment);
  }
  // `hofa derive SPEC -o out` is refused with exactly `message`.
  void expect_derive_refused(const std::string& spec, const std::string& message) {
    const hofa_test::Run run = hofa("derive " + spec + " -o out");
    EXPECT_EQ(run.status, 1) << spec;
    EXPECT_EQ(run.err, message + "\n") << spec;
    EXPECT_EQ(run.out, "");
  }
  fs::path dir;
};

const std::string kSeed = (kSource / "models/planar_quadrotor.yaml").string();

// The number after `"key": ` in a JSON text (the first one).
double json_number(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key;
  return at == std::string::npos ? -1 : std::stod(json.substr(at + key.size() + 4));
}

}  // namespace

// A user's directory, a file, a FIFO or a link where hofa derive would write <model>/ is refused,
// and stays as it was; a directory of hofa's own files is replaced.
TEST_F(Outputs, DeriveReplacesOnlyADirectoryItWrote) {
  write_file(dir / "src.yaml", seed_with("name: planar_quadrotor", "name: src"));
  fs::create_directories(dir / "out/src/.git");
  write_file(dir / "out/src/main.cc", "int main() {}\n");
  expect_derive_refused("src.yaml", "out/src: error: hofa derive replaces only a directory it wrote, and this holds "
                                    "'.git', which hofa does not write; remove it or choose another output directory");
  EXPECT_TRUE(fs::is_directory(dir / "out/src/.git"));
  EXPECT_EQ(slurp(dir / "out/src/main.cc"), "int main() {}\n");

  write_file(dir / "out/planar_quadrotor", "notes");
  expect_derive_refused(kSeed, "out/planar_quadrotor: error: hofa derive replaces only a directory it wrote, and this "
                               "is not a directory; remove it or choose another output directory");
  EXPECT_EQ(slurp(dir / "out/planar_quadrotor"), "notes");
  fs::remove(dir / "out/planar_quadrotor");
  ASSERT_EQ(::mkfifo((dir / "out/planar_quadrotor").c_str(), 0600), 0);
  expect_derive_refused(kSeed, "out/planar_quadrotor: error: hofa derive replaces only a directory it wrote, and this "
                               "is not a directory; remove it or choose another output directory");
  fs::remove(dir / "out/planar_quadrotor");
  fs::create_directory(dir / "elsewhere");
  fs::create_directory_symlink(dir / "elsewhere", dir / "out/planar_quadrotor");
  expect_derive_refused(kSeed, "out/planar_quadrotor: error: hofa derive replaces only a directory it wrote, and this "
                               "is a symbolic link; remove it or choose another output directory");
  EXPECT_TRUE(fs::is_symlink(dir / "out/planar_quadrotor"));
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  fs::remove(dir / "out/planar_quadrotor");

  // hofa's own output is replaced, also a C target's beside it; a file added to it is not lost.
  ASSERT_EQ(hofa("derive " + kSeed + " -o out").status, 0);
  const std::string header = slurp(dir / "out/planar_quadrotor/planar_quadrotor.h");
  ASSERT_EQ(hofa("derive " + kSeed + " -o out --target c").status, 0);
  EXPECT_TRUE(fs::exists(dir / "out/planar_quadrotor/planar_quadrotor.c"));
  ASSERT_EQ(hofa("derive " + kSeed + " -o out").status, 0);
  EXPECT_EQ(slurp(dir / "out/planar_quadrotor/planar_quadrotor.h"), header);
  write_file(dir / "out/planar_quadrotor/todo.txt", "mine");
  expect_derive_refused(kSeed, "out/planar_quadrotor: error: hofa derive replaces only a directory it wrote, and this "
                               "holds 'todo.txt', which hofa does not write; remove it or choose another output directory");
  EXPECT_EQ(slurp(dir / "out/planar_quadrotor/todo.txt"), "mine");
  fs::remove(dir / "out/planar_quadrotor/todo.txt");

  // The spec itself, under one of the names hofa writes, is an input: never replaced.
  fs::copy_file(kSeed, dir / "out/planar_quadrotor/planar_quadrotor.md", fs::copy_options::overwrite_existing);
  expect_derive_refused("out/planar_quadrotor/planar_quadrotor.md",
                        "out/planar_quadrotor: error: hofa derive replaces only a directory it wrote, and this holds "
                        "the spec itself ('planar_quadrotor.md'); remove it or choose another output directory");
  EXPECT_EQ(slurp(dir / "out/planar_quadrotor/planar_quadrotor.md"), slurp(kSeed));
}

// Two outputs of one file, an output that is an input, "-" twice: refused before any work.
TEST_F(Outputs, NoOutputIsAnInputOrAnotherOutput) {
  fs::copy_file(kSeed, dir / "seed.yaml");
  fs::create_directory(dir / "sub");
  const std::string spec = slurp(dir / "seed.yaml");
  write_file(dir / "old.csv", "old");
  ASSERT_EQ(::link((dir / "old.csv").c_str(), (dir / "hard.json").c_str()), 0);
  const std::pair<std::string, std::string> cases[] = {
      {"sim seed.yaml --csv out --json out", "out: error: --csv and --json name the same file"},
      {"sim seed.yaml --csv out --json ./sub/../out", "./sub/../out: error: --csv and --json name the same file"},
      {"sim seed.yaml --csv out --json ./out", "./out: error: --csv and --json name the same file"},
      {"sim seed.yaml --csv old.csv --plot hard.json", "hard.json: error: --csv and --plot name the same file"},
      {"sim seed.yaml --json seed.yaml", "seed.yaml: error: --json names the spec, an input of the command"},
      {"sim seed.yaml --csv - --json -", "error: --csv and --json would both write to standard output ('-')"},
      {"sweep seed.yaml --trials 2 --plot seed.yaml", "seed.yaml: error: --plot names the spec, an input of the command"},
      {"sweep merge a.json b.json --json a.json",
       "a.json: error: --json names the shard a.json, an input of the command"},
  };
  for (const auto& [arguments, message] : cases) {
    const hofa_test::Run run = hofa(arguments);
    EXPECT_EQ(run.status, 1) << arguments;
    EXPECT_EQ(run.err, message + "\n") << arguments;
    EXPECT_FALSE(fs::exists(dir / "out")) << arguments;
    EXPECT_FALSE(fs::exists(dir / "cache")) << arguments << ": compiled before refusing";
  }
  EXPECT_EQ(slurp(dir / "seed.yaml"), spec);
  EXPECT_EQ(slurp(dir / "old.csv"), "old");
  // The MJCF model a --plant mujoco run flies is an input too.
  fs::copy_file(kSource / "models/planar_quadrotor.xml", dir / "planar_quadrotor.xml");
  const std::string model = slurp(dir / "planar_quadrotor.xml");
  const hofa_test::Run mujoco = hofa("sim seed.yaml --plant mujoco --json planar_quadrotor.xml");
  EXPECT_EQ(mujoco.status, 1);
  EXPECT_EQ(mujoco.err, "planar_quadrotor.xml: error: --json names the MJCF model's file planar_quadrotor.xml, an "
                        "input of the command\n");
  EXPECT_EQ(slurp(dir / "planar_quadrotor.xml"), model);
  // So is a file the model includes: the arm's actuators moved into act.xml.
  fs::create_directory(dir / "arm");
  fs::copy_file(kSource / "models/two_link_arm.yaml", dir / "arm/two_link_arm.yaml");
  std::string arm = slurp(kSource / "models/two_link_arm.xml");
  const std::size_t begin = arm.find("<actuator>"), end = arm.find("</actuator>") + std::string("</actuator>").size();
  ASSERT_NE(begin, std::string::npos);
  const std::string actuators = arm.substr(begin, end - begin);
  arm.erase(begin, end - begin);
  arm.insert(arm.find("<worldbody>"), "<include file=\"act.xml\"/>\n");
  write_file(dir / "arm/two_link_arm.xml", arm);
  write_file(dir / "arm/act.xml", "<mujoco>" + actuators + "</mujoco>\n");
  const hofa_test::Run included = hofa("sim arm/two_link_arm.yaml --plant mujoco --duration 0.1 --json arm/act.xml");
  EXPECT_EQ(included.status, 1);
  EXPECT_EQ(included.err, "arm/act.xml: error: --json names the MJCF model's file arm/act.xml, an input of the command\n");
  EXPECT_EQ(slurp(dir / "arm/act.xml"), "<mujoco>" + actuators + "</mujoco>\n");
  EXPECT_EQ(hofa("sim arm/two_link_arm.yaml --plant mujoco --duration 0.1 --json arm/out.json").status, 0);
  // /dev/null takes any number of outputs.
  EXPECT_EQ(hofa("sim seed.yaml --duration 0.01 --csv /dev/null --json /dev/null").status, 0);
}

// A file replaced is written through a temporary that nobody else may read (0600) however the
// file it replaces is set, and it keeps the old file's mode.
TEST_F(Outputs, ATemporaryIsPrivateWhileItIsWritten) {
  const fs::path target = dir / "rows.csv";
  write_file(target, "old");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  const int watch = ::inotify_init1(IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(::inotify_add_watch(watch, dir.c_str(), IN_CREATE), 0);
  std::atomic<unsigned> seen_mode{0};
  std::thread watcher([&] {
    alignas(inotify_event) char buffer[4096];
    const ssize_t got = ::read(watch, buffer, sizeof buffer);  // the temporary's creation
    const auto* event = reinterpret_cast<const inotify_event*>(buffer);
    struct stat s {};
    if (got > 0 && event->len > 0 && ::stat((dir / event->name).c_str(), &s) == 0) seen_mode = s.st_mode & 07777;
  });
  const mode_t previous = ::umask(022);
  hofa::write_output(target.string(), std::string(std::size_t{64} << 20, 'x'));  // long enough to be seen
  ::umask(previous);
  watcher.join();
  ::close(watch);
  EXPECT_EQ(seen_mode.load(), 0600u) << "the temporary was readable by others while it was written";
  EXPECT_EQ(fs::status(target).permissions(), fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::file_size(target), std::size_t{64} << 20);
}

// A new file gets the mode the umask gives (0666 & ~umask), as any program's output does: 0644
// under 022, 0640 under 027; only its temporary was private.
TEST_F(Outputs, ANewFileGetsTheUmasksMode) {
  for (const auto& [mask, mode] : {std::pair{mode_t{022}, 0644u}, std::pair{mode_t{027}, 0640u}}) {
    const fs::path target = dir / ("new-" + std::to_string(mode) + ".csv");
    const mode_t previous = ::umask(mask);
    hofa::write_output(target.string(), "t,x\n0,0\n");
    ::umask(previous);
    struct stat s {};
    ASSERT_EQ(::stat(target.c_str(), &s), 0);
    EXPECT_EQ(s.st_mode & 07777, mode) << "umask " << mask;
  }
}

// The cache's key holds the compiler: a law built with CXX="c++ -ffast-math" is never served to
// a plain run, whose figures are those of a fresh cache.
TEST_F(Outputs, TheLawCacheKnowsItsCompiler) {
  const std::string run = "sim " + kSeed + " --duration 2 --json -";
  const hofa_test::Run fast = hofa(run, "CXX='c++ -ffast-math'");
  ASSERT_EQ(fast.status, 0) << fast.err;
  const hofa_test::Run plain = hofa(run);
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.err.find("hofa: compiled law "), std::string::npos) << plain.err;
  const fs::path alone = dir / "alone";
  const hofa_test::Run reference = run_hofa(run, dir, "HOFA_CACHE_DIR='" + alone.string() + "'");
  ASSERT_EQ(reference.status, 0) << reference.err;
  EXPECT_EQ(json_number(plain.out, "max_deviation_from_linear"), json_number(reference.out, "max_deviation_from_linear"));
  EXPECT_EQ(hofa(run).err.rfind("hofa: law from cache ", 0), 0u);
}

// Each field of the law cache's key changed alone changes the key: an argument, a file's name,
// a file's bytes, the compiler's words ($CXX).
TEST(LawCacheKey, EachFieldChangedAloneChangesTheKey) {
  const hofa::GeneratedFile code{"law.c", "int law;\n"}, renamed{"other.c", code.content}, edited{"law.c", "int law ;\n"};
  const std::vector<std::string> arguments = {"-O2", "-c"};
  struct Restore {  // $CXX as the process had it, for the tests after this one, whatever fails
    const char* given = std::getenv("CXX");
    std::string before = given != nullptr ? given : "";
    ~Restore() { given != nullptr ? ::setenv("CXX", before.c_str(), 1) : ::unsetenv("CXX"); }
  } restore;
  ::setenv("CXX", "c++", 1);
  const std::string key = hofa::law_cache_key({&code}, arguments);
  EXPECT_EQ(hofa::law_cache_key({&code}, arguments), key);
  EXPECT_NE(hofa::law_cache_key({&code}, {"-O3", "-c"}), key);
  EXPECT_NE(hofa::law_cache_key({&renamed}, arguments), key);
  EXPECT_NE(hofa::law_cache_key({&edited}, arguments), key);
  ::setenv("CXX", "c++ -ffast-math", 1);
  EXPECT_NE(hofa::law_cache_key({&code}, arguments), key);
}

// The compiler's bytes are its identity too: a compiler replaced at the same path (an upgrade)
// never gets the objects of the one before. Here a wrapper of c++ gains a comment.
TEST_F(Outputs, TheLawCacheKnowsItsCompilersBytes) {
  const fs::path wrapper = dir / "cxx";
  write_file(wrapper, "#!/bin/sh\nexec c++ \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const std::string run = "sim " + kSeed + " --duration 0.01";
  const std::string cxx = "CXX='" + wrapper.string() + "'";
  ASSERT_EQ(hofa(run, cxx).status, 0);
  const hofa_test::Run cached = hofa(run, cxx);
  EXPECT_EQ(cached.err.rfind("hofa: law from cache ", 0), 0u) << cached.err;
  write_file(wrapper, "#!/bin/sh\n# upgraded\nexec c++ \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const hofa_test::Run upgraded = hofa(run, cxx);
  ASSERT_EQ(upgraded.status, 0) << upgraded.err;
  EXPECT_NE(upgraded.err.find("hofa: compiled law "), std::string::npos) << upgraded.err;
}

// An object that verifies but was built for another machine (its ELF class changed, its hash
// recorded anew, as a cross compiler's would be) is rebuilt, never loaded or fatal.
TEST_F(Outputs, AnObjectForAnotherMachineIsRebuilt) {
  ASSERT_EQ(hofa("sim " + kSeed + " --duration 0.01").status, 0);
  fs::path object;
  for (const auto& e : fs::directory_iterator(dir / "cache"))
    if (fs::exists(e.path() / "law.so")) object = e.path() / "law.so";
  ASSERT_FALSE(object.empty());
  std::string bytes = slurp(object);
  ASSERT_GT(bytes.size(), 20u);
  bytes[4] = bytes[4] == 2 ? 1 : 2;  // EI_CLASS: ELFCLASS32 <-> ELFCLASS64
  fs::remove(object);
  write_file(object, bytes);
  fs::permissions(object, fs::perms::owner_all);
  fs::remove(object.string() + ".sha256");
  write_file(object.string() + ".sha256", hofa::sha256_hex(bytes) + "\n");
  fs::permissions(object.string() + ".sha256", fs::perms::owner_read | fs::perms::owner_write);
  const hofa_test::Run run = hofa("sim " + kSeed + " --duration 0.01");
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err.rfind("hofa: rebuilding the cached law (the object is not for this machine (its ELF class, byte "
                          "order or machine differs))\nhofa: compiled law ", 0), 0u) << run.err;
}

// The processor's key is read on every architecture: x86's flags, aarch64's Features (each
// distinct line of a big.LITTLE machine), and none where the file lists neither.
TEST(ProcessorFlags, AreReadOnX86AndAarch64AndEmptyElsewhere) {
  EXPECT_EQ(hofa::processor_flags("processor\t: 0\nflags\t\t: fpu sse2 avx2\nbugs\t\t: none\n"
                                  "processor\t: 1\nflags\t\t: fpu sse2 avx2\n"),
            "flags\t\t: fpu sse2 avx2\n");
  EXPECT_EQ(hofa::processor_flags("processor\t: 0\nBogoMIPS\t: 48.00\nFeatures\t: fp asimd crc32\nCPU part\t: 0xd03\n"
                                  "processor\t: 4\nFeatures\t: fp asimd crc32 atomics\nCPU part\t: 0xd08\n"),
            "Features\t: fp asimd crc32\nFeatures\t: fp asimd crc32 atomics\n");
  EXPECT_EQ(hofa::processor_flags("processor\t: 0\nhart\t\t: 0\nisa\t\t: rv64imafdc\nmmu\t\t: sv39\n"), "");
  EXPECT_EQ(hofa::processor_flags("flagsome: x\n"), "");
}

namespace {

// hofa started with `arguments` in `directory`, its law cache there and its TMPDIR there
// (directory/tmp, made first); its pid.
pid_t start_hofa(const std::vector<std::string>& arguments, const fs::path& directory) {
  fs::create_directories(directory / "tmp");
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(directory.c_str()) != 0) ::_exit(126);
    ::setenv("HOFA_CACHE_DIR", (directory / "cache").c_str(), 1);
    ::setenv("TMPDIR", (directory / "tmp").c_str(), 1);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0), ::dup2(null, 1), ::dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(HOFA_BINARY)};
    for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(HOFA_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

// The first entry of `directory` whose name starts with `prefix` (a directory, if asked: a
// staging directory has its lock beside it), waited for (up to 60 s).
fs::path wait_for_entry(const fs::path& directory, const std::string& prefix, bool directories_only = false) {
  for (int tries = 0; tries < 6000; ++tries) {
    std::error_code error;
    for (const auto& e : fs::directory_iterator(directory, error)) {
      if (e.path().filename().string().rfind(prefix, 0) == 0 && (!directories_only || e.is_directory())) return e.path();
    }
    ::usleep(10000);
  }
  return {};
}

// The processes whose command line names `text`.
int processes_naming(const std::string& text) {
  int count = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string line = slurp(e.path() / "cmdline");
    if (line.find(text) != std::string::npos) ++count;
  }
  return count;
}

// A sweep of the 6-DOF rigid model that compiles its fused law (some seconds), started in
// `directory` and returned once the driver and cc1plus both run; `staging` its directory ("" if
// the compile never started).
pid_t start_fused_compile(const fs::path& directory, fs::path& staging) {
  const std::string spec = (kSource / "models/quadrotor_6dof_rigid.yaml").string();
  const pid_t pid = start_hofa({"sweep", spec, "--trials", "2000", "--duration", "10"}, directory);
  staging = wait_for_entry(directory / "cache", ".law.staging-", true);
  if (staging.empty() || wait_for_entry(staging, "plugin.cc").empty()) return staging.clear(), pid;
  for (int tries = 0; tries < 3000 && processes_naming(staging.string() + "/plugin.cc") < 2; ++tries) ::usleep(10000);
  if (processes_naming(staging.string() + "/plugin.cc") < 2) staging.clear();  // the driver and cc1plus
  return pid;
}

}  // namespace

// SIGTERM while the fused law compiles: hofa ends by that signal, the compiler and what it
// started are gone, and the cache holds no staging directory or lock.
TEST_F(Outputs, ASignalDuringTheCompileLeavesNothingBehind) {
  fs::path staging;
  const pid_t pid = start_fused_compile(dir, staging);
  ASSERT_FALSE(staging.empty());
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  for (int tries = 0; tries < 500 && processes_naming(staging.string()) > 0; ++tries) ::usleep(10000);
  EXPECT_EQ(processes_naming(staging.string()), 0) << "a compiler outlived hofa";
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / "cache")) left.push_back(e.path().filename().string());
  EXPECT_TRUE(left.empty() || left == std::vector<std::string>{"objects"}) << left.front();
  // The compiler's own temporaries (cc*.s) went into the staging directory, not TMPDIR.
  for (const auto& e : fs::directory_iterator(dir / "tmp")) ADD_FAILURE() << "left in TMPDIR: " << e.path();
}

// SIGKILL, which no handler sees, while the fused law compiles: the guardian kills the
// compiler's group (cc1plus included, which the driver's PR_SET_PDEATHSIG does not reach); the
// staging directory stays for the next run, whose cleanup takes its free lock.
TEST_F(Outputs, ACompilerDiesWithAKilledHofa) {
  fs::path staging;
  const pid_t pid = start_fused_compile(dir, staging);
  ASSERT_FALSE(staging.empty());
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  for (int tries = 0; tries < 300 && processes_naming(staging.string()) > 0; ++tries) ::usleep(10000);
  EXPECT_EQ(processes_naming(staging.string()), 0) << "a compiler outlived a killed hofa";
  ASSERT_EQ(hofa("sim " + kSeed + " --duration 0.01").status, 0);  // a compile: it cleans the cache's staging
  for (const auto& e : fs::directory_iterator(dir / "cache")) {
    EXPECT_EQ(e.path().filename().string().find(".law.staging-"), std::string::npos) << "left: " << e.path();
  }
}

// A compile past its budget is stopped, with its process group, and said so.
TEST_F(Outputs, ACompilePastItsBudgetIsStopped) {
  const hofa_test::Run run = hofa("sweep " + (kSource / "models/quadrotor_6dof_rigid.yaml").string() +
                                  " --trials 2000 --duration 10 --compile-time-limit 0.5");
  EXPECT_EQ(run.status, 1);
  EXPECT_EQ(run.err, "error: compiling the law ran past its budget of 0.5 s and was stopped (--compile-time-limit "
                     "raises it)\n");
  // The group was killed; a compiler still exiting under load is given a second, as above.
  for (int tries = 0; tries < 100 && processes_naming((dir / "cache").string()) > 0; ++tries) ::usleep(10000);
  EXPECT_EQ(processes_naming((dir / "cache").string()), 0) << "a compiler outlived hofa";
  for (const auto& e : fs::directory_iterator(dir / "cache")) ADD_FAILURE() << "left: " << e.path();
}

// SIGINT while a large CSV is written: its temporary is removed, the old file stays whole.
TEST_F(Outputs, ASignalDuringAWriteLeavesTheOldFile) {
  write_file(dir / "big.csv", "old");
  ASSERT_EQ(hofa("sim " + kSeed + " --duration 0.01").status, 0);  // the law cached: the run starts at once
  const int watch = ::inotify_init1(IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(::inotify_add_watch(watch, dir.c_str(), IN_CREATE), 0);
  const pid_t pid = start_hofa({"sim", kSeed, "--duration", "1000", "--csv", "big.csv"}, dir);
  alignas(inotify_event) char buffer[4096];
  ASSERT_GT(::read(watch, buffer, sizeof buffer), 0);  // the temporary is created
  ::close(watch);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
  EXPECT_EQ(slurp(dir / "big.csv"), "old");
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".big.csv.tmp-"), std::string::npos) << "left: " << e.path();
  }
}

// What reaches a terminal from a spec, an MJCF file or a shard: C0 and C1 controls (U+009B is a
// CSI, U+009D an OSC, in UTF-8 or as raw bytes) and malformed UTF-8 become '?'; text stays.
TEST(Printable, TurnsEveryControlAndMalformedByteIntoAQuestionMark) {
  EXPECT_EQ(hofa::printable("a\x1b]0;title\x07z"), "a?]0;title?z");
  EXPECT_EQ(hofa::printable("\xc2\x9b" "2J and \xc2\x9d" "0;t"), "?2J and ?0;t");
  EXPECT_EQ(hofa::printable("\x9b" "2J \x80\xff \xc0\xaf \xed\xa0\x80"), "?2J ?? ?? ???");
  EXPECT_EQ(hofa::printable("θ' ω\xc2\xa0 ✓ \xf0\x9f\x9a\x81"), "θ' ω\xc2\xa0 ✓ \xf0\x9f\x9a\x81");
  EXPECT_EQ(hofa::printable("two\nlines\x7f", true), "two\nlines?");
  EXPECT_EQ(hofa::printable("two\nlines"), "two?lines");
  EXPECT_EQ(hofa::Error({"m\xc2\x9b.yaml", 3, 4}, "bad \xc2\x9d").what(), std::string("m?.yaml:3:4: error: bad ?"));
}

// A run past its wall-time budget ends with an error, whatever it was doing (here a 1e7-sample
// flight inside the compiled law, of some seconds), and leaves no output or temporary.
TEST_F(Outputs, ARunPastItsBudgetEnds) {
  ASSERT_EQ(hofa("sim " + kSeed + " --duration 0.01").status, 0);  // the law cached
  const hofa_test::Run run = hofa("sim " + kSeed + " --duration 10000 --run-time-limit 0.5 --csv rows.csv");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("\nerror: the run took more than 0.5 s (--run-time-limit raises it)\n"), std::string::npos)
      << run.err;
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find("rows.csv"), std::string::npos) << "left: " << e.path();
  }
}

// The trajectories of every controller together are bounded (1.5 GB of doubles), before any
// work: a run of 1e7 samples of the seed with three controllers would hold 3.4 GB.
TEST_F(Outputs, EveryControllersTrajectoryCountsInTheBound) {
  const hofa_test::Run three = hofa("sim " + kSeed + " --duration 10000 --baseline pid --paper-form --csv rows.csv");
  EXPECT_EQ(three.status, 1);
  EXPECT_EQ(three.err, "error: --duration times --rate asks for 1e+07 samples (3.36 GB of trajectory for 3 "
                       "controllers); at most 1e7 samples and 1.5 GB\n");
  const hofa_test::Run over = hofa("sim " + kSeed + " --duration 10001");
  EXPECT_EQ(over.err, "error: --duration times --rate asks for 1.0001e+07 samples (1.12011 GB of trajectory for 1 "
                      "controller); at most 1e7 samples and 1.5 GB\n");
  EXPECT_FALSE(fs::exists(dir / "cache"));
  EXPECT_FALSE(fs::exists(dir / "rows.csv"));
}

// The compile's and the run's budgets are positive finite numbers, refused otherwise before any
// work, as the derivation's are.
TEST_F(Outputs, BudgetsMustBePositiveAndFinite) {
  const std::tuple<const char*, const char*, const char*> options[] = {
      {"--run-time-limit", "seconds", "1e+06"}, {"--compile-time-limit", "seconds", "1e+06"},
      {"--compile-memory-limit", "MiB", "1e+07"}};
  for (const auto& [option, unit, most] : options) {
    for (const char* value : {"nan", "inf", "0", "-1", "1e+19"}) {
      const hofa_test::Run run = hofa("sim " + kSeed + " " + option + " " + value);
      EXPECT_EQ(run.status, 1) << option << " " << value;
      EXPECT_EQ(run.err, std::string("error: ") + option + " must be a positive finite number of " + unit +
                             ", at most " + most + ", got " + value + "\n");
    }
  }
  EXPECT_FALSE(fs::exists(dir / "cache"));
}

// A replaced file keeps its set-ID bits (as root the owner is restored first: a change of owner
// clears them).
TEST_F(Outputs, AReplacedFileKeepsItsSetIdBits) {
  const fs::path target = dir / "tool";
  write_file(target, "old");
  ASSERT_EQ(::chmod(target.c_str(), 04755), 0);
  hofa::write_output(target.string(), "new");
  struct stat s {};
  ASSERT_EQ(::stat(target.c_str(), &s), 0);
  EXPECT_EQ(s.st_mode & 07777, 04755u);
  EXPECT_EQ(slurp(target), "new");
}

// An edited compiler wrapper is another compiler: its bytes are in the law cache's key.
TEST_F(Outputs, AnEditedCompilerWrapperCompilesAnew) {
  const fs::path wrapper = dir / "cxx";
  write_file(wrapper, "#!/bin/sh\nexec c++ \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  const std::string run = "sim " + kSeed + " --duration 0.01";
  const std::string cxx = "CXX='" + wrapper.string() + "'";
  ASSERT_EQ(hofa(run, cxx).err.rfind("hofa: compiled law ", 0), 0u);
  ASSERT_EQ(hofa(run, cxx).err.rfind("hofa: law from cache ", 0), 0u);
  write_file(wrapper, "#!/bin/sh\nexec c++ -ffast-math \"$@\"\n");
  EXPECT_EQ(hofa(run, cxx).err.rfind("hofa: compiled law ", 0), 0u);
}

// What the command line quotes back (CLI11's messages, the paths hofa wrote) reaches the
// terminal printable: no escape sequence of an argument acts on it.
TEST_F(Outputs, ArgumentsAreQuotedBackPrintable) {
  const hofa_test::Run rate = hofa("sim " + kSeed + " --rate \"$(printf '\\033]0;owned\\007\\033[2J')\"");
  EXPECT_NE(rate.status, 0);
  EXPECT_EQ(rate.err.find('\x1b'), std::string::npos) << rate.err;
  EXPECT_NE(rate.err.find("?]0;owned??[2J"), std::string::npos) << rate.err;
  const hofa_test::Run derived = hofa("derive " + kSeed + " -o \"$(printf 'out\\033[2J')\"");
  EXPECT_EQ(derived.status, 0) << derived.err;
  EXPECT_EQ(derived.out, "wrote out?[2J/planar_quadrotor/ (modified HOFA (Sec. III, Assumption 2))\n");
}
