#pragma once
/// Starts and stops child processes for `daisy demo`. Each child runs in its own process group
/// (owned by the supervisor), with PR_SET_PDEATHSIG = SIGKILL so that none outlives the supervisor,
/// even after a kill -9 of it, with SIGINT/SIGTERM unblocked and its stdout/stderr in a log file.
/// Call start() from one thread that lives as long as the children: PR_SET_PDEATHSIG fires when the
/// thread that forked exits. No DDS here.

#include <chrono>
#include <string>
#include <sys/types.h>
#include <vector>

namespace daisy::tools {

/// One process to start.
struct ProcessSpec {
  std::string name;        ///< instance name, e.g. "feature/wmr1-fwd"
  std::string executable;  ///< path of the program
  std::vector<std::string> args;  ///< arguments after argv[0]
  std::string log_path;    ///< stdout and stderr go here (appended); empty: inherit the supervisor's
};

/// A child as the supervisor knows it.
struct ChildState {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  bool stop_requested = false;  ///< the supervisor sent SIGTERM/SIGKILL
  int wait_status = 0;          ///< waitpid() status once ended
  std::string ended;            ///< "running", "exit N", "signal N (name)"
  std::string log_path;         ///< where its stdout/stderr go (empty: inherited)
};

/// "exit N" or "signal N (name)" for a waitpid() status.
std::string describeWaitStatus(int wait_status);

/// `argv[0] args...` with arguments containing spaces quoted, for logs.
std::string commandLine(const ProcessSpec& spec);

class Supervisor {
 public:
  Supervisor() = default;
  /// Stops every child still running (stopAll with a 2 s grace).
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Forks and execs `spec`. Returns the child's pid. Throws std::runtime_error naming the program
  /// and the reason when fork or exec fails (exec failure is reported back through a CLOEXEC pipe).
  pid_t start(const ProcessSpec& spec);

  /// Reaps children that ended (non-blocking). Returns the indices (into children()) that ended now.
  std::vector<std::size_t> poll();

  /// SIGTERM to every running child's process group, then SIGKILL to the groups still alive after
  /// `grace`. Returns when every child was reaped.
  void stopAll(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

  /// SIGTERM then SIGKILL after `grace` to one child (by index).
  void stop(std::size_t index, std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

  const std::vector<ChildState>& children() const { return children_; }
  bool anyRunning() const;

 private:
  void reap(std::size_t index, int wait_status);
  std::vector<ChildState> children_;
};

}  // namespace daisy::tools
