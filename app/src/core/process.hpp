#pragma once
// Running external tools (SUMO's netconvert and sumo) without a shell.

#include <atomic>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace interplay::app {

/// The first executable `program` on PATH, or "".
std::string find_on_path(const std::string& program);

/// Runs argv[0] with argv (no shell), stdout and stderr into `log` (appended to with `append`),
/// with `env` added to the environment where not already set; returns its exit status (-1: it
/// could not start or died of a signal). Once `*stop` turns true the child is sent SIGINT (once)
/// and still waited for, so it can save what it has.
int run_program(const std::vector<std::string>& argv, const std::filesystem::path& log,
                const std::vector<std::pair<std::string, std::string>>& env = {}, bool append = false,
                const std::atomic<bool>* stop = nullptr);

/// A program running beside interplay (a `sumo` serving TraCI): started without a shell, its
/// output into a log, killed (SIGKILL) and reaped when this object goes, and killed by the kernel
/// if interplay dies first, so nothing is left running.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log,
               const std::vector<std::pair<std::string, std::string>>& env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// False once it has exited (its status then in status()).
  bool running();
  /// Waits up to `timeout_s` for it to exit on its own (SUMO writing its outputs after a TraCI
  /// close); true when it has.
  bool wait_exit(double timeout_s);
  /// "exit status N", "killed by signal N" or "running".
  std::string status();
  void kill();

 private:
  int pid_ = -1;
  int wait_status_ = 0;
  bool reaped_ = false;
};

/// SUMO's tools look for their XML schemata under SUMO_HOME: Debian's, where installed.
std::vector<std::pair<std::string, std::string>> sumo_environment();

/// netconvert (at `netconvert_bin`) on DIR/NAME.{nod,edg,con}.xml into DIR/NAME.net.xml, keeping
/// interplay's coordinates, its log in DIR/netconvert.log; returns its exit status.
int build_sumo_network(const std::string& netconvert_bin, const std::filesystem::path& dir, const std::string& name);
/// The same with other connections (the sweep's), into another network file and log.
int build_sumo_network(const std::string& netconvert_bin, const std::filesystem::path& dir, const std::string& name,
                       const std::filesystem::path& connections, const std::filesystem::path& network, const std::filesystem::path& log);

}  // namespace interplay::app
