#include "supervisor.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace daisy::tools {

std::string describeWaitStatus(int wait_status) {
  if (WIFEXITED(wait_status)) return "exit " + std::to_string(WEXITSTATUS(wait_status));
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    const char* name = strsignal(sig);
    return "signal " + std::to_string(sig) + " (" + (name ? name : "?") + ")";
  }
  return "status " + std::to_string(wait_status);
}

std::string commandLine(const ProcessSpec& spec) {
  std::string out = spec.executable;
  for (const std::string& arg : spec.args) {
    out += ' ';
    if (arg.empty() || arg.find_first_of(" \t\"'") != std::string::npos) {
      out += '\'' + arg + '\'';
    } else {
      out += arg;
    }
  }
  return out;
}

Supervisor::~Supervisor() { stopAll(); }

pid_t Supervisor::start(const ProcessSpec& spec) {
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  std::vector<std::string> storage;
  storage.push_back(spec.executable);
  storage.insert(storage.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);

  int log_fd = -1;
  if (!spec.log_path.empty()) {
    log_fd = ::open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot open log file " + spec.log_path + ": " + std::strerror(errno));
  }
  int report_pipe[2];
  if (::pipe2(report_pipe, O_CLOEXEC) != 0) {
    if (log_fd >= 0) ::close(log_fd);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(report_pipe[0]);
    ::close(report_pipe[1]);
    if (log_fd >= 0) ::close(log_fd);
    throw std::runtime_error("cannot start " + spec.executable + ": fork: " + std::strerror(error));
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the supervisor died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGPIPE, SIG_DFL);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::execv(argv[0], argv.data());
    const int error = errno;
    [[maybe_unused]] ssize_t n = ::write(report_pipe[1], &error, sizeof(error));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also in the parent, so the group exists before we ever signal it
  ::close(report_pipe[1]);
  if (log_fd >= 0) ::close(log_fd);
  int exec_error = 0;
  ssize_t got;
  do {
    got = ::read(report_pipe[0], &exec_error, sizeof(exec_error));
  } while (got < 0 && errno == EINTR);
  ::close(report_pipe[0]);
  if (got == static_cast<ssize_t>(sizeof(exec_error))) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    throw std::runtime_error("cannot run " + spec.executable + ": " + std::strerror(exec_error));
  }
  ChildState child;
  child.name = spec.name;
  child.pid = pid;
  child.running = true;
  child.ended = "running";
  child.log_path = spec.log_path;
  children_.push_back(std::move(child));
  return pid;
}

void Supervisor::reap(std::size_t index, int wait_status) {
  ChildState& child = children_[index];
  child.running = false;
  child.wait_status = wait_status;
  child.ended = describeWaitStatus(wait_status);
  // The group may hold grandchildren: make sure none is left.
  ::kill(-child.pid, SIGKILL);
}

std::vector<std::size_t> Supervisor::poll() {
  std::vector<std::size_t> ended;
  for (std::size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].running) continue;
    int status = 0;
    const pid_t got = ::waitpid(children_[i].pid, &status, WNOHANG);
    if (got == children_[i].pid) {
      reap(i, status);
      ended.push_back(i);
    }
  }
  return ended;
}

bool Supervisor::anyRunning() const {
  for (const ChildState& child : children_)
    if (child.running) return true;
  return false;
}

void Supervisor::stop(std::size_t index, std::chrono::milliseconds grace) {
  ChildState& child = children_.at(index);
  if (!child.running) return;
  child.stop_requested = true;
  ::kill(-child.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (child.running) {
    int status = 0;
    const pid_t got = ::waitpid(child.pid, &status, WNOHANG);
    if (got == child.pid) {
      reap(index, status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(-child.pid, SIGKILL);
      if (::waitpid(child.pid, &status, 0) == child.pid) reap(index, status);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void Supervisor::stopAll(std::chrono::milliseconds grace) {
  for (ChildState& child : children_) {
    if (!child.running) continue;
    child.stop_requested = true;
    ::kill(-child.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (anyRunning() && std::chrono::steady_clock::now() < deadline) {
    poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (std::size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].running) continue;
    ::kill(-children_[i].pid, SIGKILL);
    int status = 0;
    if (::waitpid(children_[i].pid, &status, 0) == children_[i].pid) reap(i, status);
  }
}

}  // namespace daisy::tools
