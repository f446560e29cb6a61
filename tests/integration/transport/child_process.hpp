#pragma once
// A child process for the integration tests: stdout and stderr go to files in a temporary
// directory the test owns; the destructor kills a child that is still running and removes the
// directory.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace daisy::transport::testing {

/// A temporary directory removed with everything in it when this goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "daisy-transport-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

class ChildProcess {
 public:
  /// Starts argv[0] with the given arguments; output goes to <dir>/<name>.out and .err.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& dir, const std::string& name)
      : out_path_(dir / (name + ".out")), err_path_(dir / (name + ".err")) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Asks the child to end (SIGTERM).
  void terminate() {
    if (running()) ::kill(pid_, SIGTERM);
  }
  /// Interrupts the child (SIGINT), for tools that clean up only on Ctrl-C.
  void interrupt() {
    if (running()) ::kill(pid_, SIGINT);
  }

  bool started() const { return pid_ > 0; }
  bool running() const { return pid_ > 0 && !exit_code_.has_value() && !signalled_; }

  /// Waits for the child to end; its exit code, or nullopt on timeout or if it died by a signal.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        if (WIFEXITED(status)) exit_code_ = WEXITSTATUS(status);
        else signalled_ = true;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_code_;
  }

  /// Waits until stdout contains `text`; false on timeout or if the child ended without it.
  bool waitForOutput(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (output().find(text) != std::string::npos) return true;
      if (!running() || std::chrono::steady_clock::now() >= deadline) return false;
      wait(std::chrono::milliseconds(0));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::string output() const { return readFile(out_path_); }
  std::string errors() const { return readFile(err_path_); }

 private:
  static std::string readFile(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::filesystem::path out_path_;
  std::filesystem::path err_path_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  bool signalled_ = false;
};

}  // namespace daisy::transport::testing
