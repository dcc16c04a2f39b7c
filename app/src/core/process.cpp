#include "core/process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace interplay::app {

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  const std::string p = path ? path : "";
  for (std::size_t a = 0, b; a <= p.size(); a = b + 1) {
    b = p.find(':', a);
    if (b == std::string::npos) b = p.size();
    if (b == a) continue;
    const std::filesystem::path candidate = std::filesystem::path(p.substr(a, b - a)) / program;
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

int run_program(const std::vector<std::string>& argv, const std::filesystem::path& log,
                const std::vector<std::pair<std::string, std::string>>& env, bool append, const std::atomic<bool>* stop) {
  if (argv.empty()) return -1;
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 0);
    if (std::FILE* f = std::fopen(log.c_str(), append ? "a" : "w")) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  if (!stop) {
    if (waitpid(pid, &status, 0) < 0) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // Polled rather than blocking, to pass a stop request on: 50 ms is nothing beside a job's length.
  bool told = false;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (r < 0) return -1;
    if (!told && stop->load()) {
      kill(pid, SIGINT);
      told = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log,
                           const std::vector<std::pair<std::string, std::string>>& env) {
  if (argv.empty()) throw std::runtime_error("ChildProcess: no program");
  // Everything the child needs is made before fork(): after it, in a threaded process, only
  // async-signal-safe calls are allowed.
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) envs.emplace_back(*e);
  for (const auto& [k, v] : env) {
    bool set = false;
    for (const std::string& e : envs) set |= e.rfind(k + "=", 0) == 0;
    if (!set) envs.push_back(k + "=" + v);
  }
  std::vector<char*> args, envp;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  for (std::string& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("could not start " + argv[0] + ": fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took hold
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execve(args[0], args.data(), envp.data());
    _exit(127);
  }
  pid_ = pid;
}

ChildProcess::~ChildProcess() { kill(); }

bool ChildProcess::running() {
  if (reaped_) return false;
  const pid_t r = waitpid(pid_, &wait_status_, WNOHANG);
  if (r == pid_ || r < 0) reaped_ = true;
  return !reaped_;
}

bool ChildProcess::wait_exit(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (running()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

std::string ChildProcess::status() {
  if (running()) return "running";
  if (WIFEXITED(wait_status_)) return "exit status " + std::to_string(WEXITSTATUS(wait_status_));
  if (WIFSIGNALED(wait_status_)) return "killed by signal " + std::to_string(WTERMSIG(wait_status_));
  return "ended";
}

void ChildProcess::kill() {
  if (pid_ < 0 || reaped_) return;
  ::kill(pid_, SIGKILL);
  if (waitpid(pid_, &wait_status_, 0) == pid_ || errno == ECHILD) reaped_ = true;
}

std::vector<std::pair<std::string, std::string>> sumo_environment() {
  std::error_code ec;
  if (std::filesystem::exists("/usr/share/sumo", ec)) return {{"SUMO_HOME", "/usr/share/sumo"}};
  return {};
}

int build_sumo_network(const std::string& netconvert_bin, const std::filesystem::path& dir, const std::string& name,
                       const std::filesystem::path& connections, const std::filesystem::path& network, const std::filesystem::path& log) {
  return run_program({netconvert_bin, "--node-files", (dir / (name + ".nod.xml")).string(), "--edge-files",
                      (dir / (name + ".edg.xml")).string(), "--connection-files", connections.string(), "--output-file", network.string(),
                      // netconvert moves a network to the origin unless told not to
                      "--offset.disable-normalization", "true", "--no-turnarounds", "true"},
                     log, sumo_environment());
}

int build_sumo_network(const std::string& netconvert_bin, const std::filesystem::path& dir, const std::string& name) {
  return build_sumo_network(netconvert_bin, dir, name, dir / (name + ".con.xml"), dir / (name + ".net.xml"), dir / "netconvert.log");
}

}  // namespace interplay::app
