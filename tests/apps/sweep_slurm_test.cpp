// tactex sweep submit on a real single-node Slurm started here (Debian's munged, slurmctld and
// slurmd with a generated slurm.conf on localhost ports of their own): a 4-task array of the small
// one-box sweep, merged, equals a local `--jobs 2` run of the same sweep row for row (timing columns
// aside). Every daemon started is stopped by its pid, whatever the test's outcome.

#include "csv_table.hpp"
#include "run_tactex.hpp"

#include <tactex_test/fixtures.hpp>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <pwd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace tactex {
namespace {

std::string which(const std::string& program) {
  for (const char* dir : {"/usr/sbin", "/usr/bin", "/sbin", "/bin"})
    if (fs::exists(fs::path(dir) / program)) return (fs::path(dir) / program).string();
  return "";
}

/// munged, slurmctld and slurmd in a folder of their own (short: a socket path has at most 108
/// bytes); stopped by pid and the folder removed in the destructor.
class LocalSlurm {
 public:
  LocalSlurm() : dir_(fs::temp_directory_path() / ("tactex-slurm-" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "state");
    fs::create_directories(dir_ / "spool");
    fs::permissions(dir_, fs::perms::owner_all);
    {  // a fresh munge key (munged wants it private)
      std::ifstream random("/dev/urandom", std::ios::binary);
      std::string key(1024, '\0');
      random.read(key.data(), static_cast<std::streamsize>(key.size()));
      std::ofstream(dir_ / "munge.key", std::ios::binary) << key;
      fs::permissions(dir_ / "munge.key", fs::perms::owner_read);
    }
    start({which("munged"), "-F", "-f", "--socket=" + (dir_ / "munge.sock").string(), "--key-file=" + (dir_ / "munge.key").string(),
           "--pid-file=" + (dir_ / "munged.pid").string(), "--log-file=" + (dir_ / "munged.log").string(),
           "--seed-file=" + (dir_ / "munged.seed").string()},
          dir_ / "munged.out");
    waitFor([&] { return fs::exists(dir_ / "munge.sock"); }, "munged's socket");
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    const std::string user = ::getpwuid(::getuid())->pw_name;
    const int port = 20000 + static_cast<int>(::getpid() % 20000);  // ports of this test run's own
    std::ofstream conf(dir_ / "slurm.conf");
    conf << "ClusterName=tactex\nSlurmctldHost=" << host << "\nSlurmUser=" << user << "\nSlurmdUser=" << user
         << "\nAuthType=auth/munge\nAuthInfo=socket=" << (dir_ / "munge.sock").string() << "\nCredType=cred/munge\n"
         << "SlurmctldPort=" << port << "\nSlurmdPort=" << port + 1 << "\nStateSaveLocation=" << (dir_ / "state").string()
         << "\nSlurmdSpoolDir=" << (dir_ / "spool").string() << "\nSlurmctldPidFile=" << (dir_ / "slurmctld.pid").string()
         << "\nSlurmdPidFile=" << (dir_ / "slurmd.pid").string() << "\nSlurmctldLogFile=" << (dir_ / "slurmctld.log").string()
         << "\nSlurmdLogFile=" << (dir_ / "slurmd.log").string()
         << "\nProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSwitchType=switch/none\nMpiDefault=none\n"
            "SchedulerType=sched/builtin\nSelectType=select/cons_tres\nSelectTypeParameters=CR_Core\nReturnToService=2\n"
            "JobCompType=jobcomp/none\nAccountingStorageType=accounting_storage/none\nJobAcctGatherType=jobacct_gather/none\n"
            "InactiveLimit=0\nMinJobAge=300\nKillWait=5\nWaittime=0\n"
         << "NodeName=" << host << " CPUs=" << std::max(1u, std::thread::hardware_concurrency()) << " State=UNKNOWN\n"
         << "PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
    conf.close();
    ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    start({which("slurmctld"), "-D", "-i", "-f", (dir_ / "slurm.conf").string()}, dir_ / "slurmctld.out");
    start({which("slurmd"), "-D", "-f", (dir_ / "slurm.conf").string()}, dir_ / "slurmd.out");
    waitFor([&] { return run("sinfo -h -o %t 2>/dev/null").find("idle") != std::string::npos; }, "an idle Slurm node");
  }

  ~LocalSlurm() {
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) ::kill(*it, SIGTERM);
    for (const pid_t pid : pids_) {
      bool gone = false;
      for (int k = 0; k < 50 && !gone; ++k) {
        gone = ::waitpid(pid, nullptr, WNOHANG) == pid;
        if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (!gone) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
    ::unsetenv("SLURM_CONF");
    std::error_code ignored;
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_, ignored);  // kept for a look when the test failed
  }

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  void start(const std::vector<std::string>& argv, const fs::path& log) {
    if (!error_.empty()) return;
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    pids_.push_back(pid);
  }

  template <typename F>
  void waitFor(F ready, const std::string& what) {
    if (!error_.empty()) return;
    for (int k = 0; k < 300; ++k) {
      if (ready()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    error_ = "no " + what + " after 30 s (" + dir_.string() + "); the daemons said:";
    for (const char* log : {"munged.out", "slurmctld.out", "slurmd.out", "slurmctld.log", "slurmd.log"}) {
      std::ifstream in(dir_ / log);
      std::string line, last;
      while (std::getline(in, line))
        if (!line.empty()) last = line;
      if (!last.empty()) error_ += std::string(" [") + log + "] " + last;
    }
  }

  static std::string run(const std::string& command) {
    std::string out;
    if (FILE* p = ::popen(command.c_str(), "r")) {
      char buffer[256];
      while (std::fgets(buffer, sizeof buffer, p)) out += buffer;
      ::pclose(p);
    }
    return out;
  }

  fs::path dir_;
  std::vector<pid_t> pids_;
  std::string error_;
};

TEST(SweepSlurm, AnArrayJobOnALocalSlurmGivesTheLocalRunsTables) {
  for (const char* program : {"munged", "slurmctld", "slurmd", "sbatch", "sinfo"})
    if (which(program).empty())
      GTEST_SKIP() << program << " is not installed (scripts/install-deps installs Slurm and munge): no local Slurm to test on";
  const fs::path dir = test::scratchFolder("sweep_slurm");
  const std::string scene = test::sourcePath("tests/fixtures/scenes/good/one_box.yaml");
  const fs::path spec = dir / "sweep.yaml";
  test::writeText(spec.string(), "base: {scene: " + scene + "}\nparameters:\n  config.explore.max_pushes: [2, 3]\n"
                                 "  scene.sensor.noise: [none, kinect]\nseed: 5\n");
  {
    LocalSlurm slurm;
    ASSERT_TRUE(slurm.ok()) << slurm.error();
    const CommandResult submit = tactex("sweep submit " + spec.string() + " --out " + (dir / "array").string() + " --tasks 4 --wait");
    ASSERT_EQ(submit.exit_code, 0) << submit.output;
    EXPECT_NE(submit.output.find("4 array task(s), finished"), std::string::npos) << submit.output;
  }  // the daemons stop here
  int logs = 0;
  for (const auto& entry : fs::directory_iterator(dir / "array" / "slurm")) logs += entry.path().extension() == ".out";
  EXPECT_EQ(logs, 4) << "one log per array task";
  ASSERT_EQ(tactex("sweep merge " + (dir / "array").string()).exit_code, 0);
  ASSERT_EQ(tactex("sweep run " + spec.string() + " --out " + (dir / "local").string() + " --jobs 2").exit_code, 0);
  ASSERT_EQ(tactex("sweep merge " + (dir / "local").string()).exit_code, 0);
  for (const char* table : {"results.csv", "steps.csv"}) {
    const auto array = test::deterministicRows(test::readCsvTable(dir / "array" / table));
    const auto local = test::deterministicRows(test::readCsvTable(dir / "local" / table));
    EXPECT_EQ(array.size(), local.size()) << table;
    EXPECT_EQ(array, local) << table;
  }
}

}  // namespace
}  // namespace tactex
