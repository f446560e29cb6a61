// Real child processes (sleep, sh), no DDS.
#include "supervisor.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace daisy::tools {
namespace {

using namespace std::chrono_literals;

/// True when `pid` is gone or a zombie.
bool gone(pid_t pid) {
  if (::kill(pid, 0) != 0) return true;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(stat, line);
  const auto close = line.rfind(')');
  return close == std::string::npos || (close + 2 < line.size() && line[close + 2] == 'Z');
}

bool goneWithin(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (gone(pid)) return true;
    std::this_thread::sleep_for(10ms);
  }
  return gone(pid);
}

TEST(Supervisor, StopsAChildWithSigterm) {
  Supervisor supervisor;
  const pid_t pid = supervisor.start({"sleeper", "/bin/sleep", {"30"}, ""});
  EXPECT_EQ(::getpgid(pid), pid) << "the child leads its own process group";
  EXPECT_TRUE(supervisor.poll().empty());
  supervisor.stopAll(2000ms);
  ASSERT_EQ(supervisor.children().size(), 1u);
  EXPECT_FALSE(supervisor.children()[0].running);
  EXPECT_TRUE(supervisor.children()[0].stop_requested);
  EXPECT_EQ(supervisor.children()[0].ended, "signal 15 (Terminated)");
}

TEST(Supervisor, KillsAChildThatIgnoresSigtermAfterTheGrace) {
  Supervisor supervisor;
  supervisor.start({"stubborn", "/bin/sh", {"-c", "trap '' TERM; sleep 30"}, ""});
  std::this_thread::sleep_for(200ms);  // let the shell install its trap
  const auto start = std::chrono::steady_clock::now();
  supervisor.stopAll(300ms);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(supervisor.children()[0].ended, "signal 9 (Killed)");
  EXPECT_GE(took, 300ms);
  EXPECT_LT(took, 3s);
}

TEST(Supervisor, ReportsAChildThatEndsByItself) {
  Supervisor supervisor;
  supervisor.start({"failing", "/bin/sh", {"-c", "exit 3"}, ""});
  std::vector<std::size_t> ended;
  for (int i = 0; i < 200 && ended.empty(); ++i) {
    ended = supervisor.poll();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(supervisor.children()[0].ended, "exit 3");
  EXPECT_FALSE(supervisor.children()[0].stop_requested);
  EXPECT_FALSE(supervisor.anyRunning());
}

TEST(Supervisor, ThrowsWhenTheProgramCannotRun) {
  Supervisor supervisor;
  try {
    supervisor.start({"missing", "/nonexistent/daisy-nothing", {}, ""});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot run /nonexistent/daisy-nothing: No such file or directory");
  }
  EXPECT_TRUE(supervisor.children().empty());
}

TEST(Supervisor, WritesOutputToTheLogFile) {
  char dir[] = "/tmp/daisy-supervisor-test-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string log = std::string(dir) + "/x.log";
  {
    Supervisor supervisor;
    supervisor.start({"echo", "/bin/sh", {"-c", "echo out; echo err >&2"}, log});
    for (int i = 0; i < 200 && supervisor.anyRunning(); ++i) {
      supervisor.poll();
      std::this_thread::sleep_for(10ms);
    }
  }
  std::ifstream in(log);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all, "out\nerr\n");
  std::remove(log.c_str());
  ::rmdir(dir);
}

TEST(Supervisor, StopsGrandchildrenThroughTheProcessGroup) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  Supervisor supervisor;
  // The shell starts a background sleep and reports its pid.
  supervisor.start({"parent", "/bin/sh", {"-c", "sleep 30 & echo $! >&" + std::to_string(fds[1]) + "; wait"}, ""});
  ::close(fds[1]);
  char buffer[32] = {};
  ASSERT_GT(::read(fds[0], buffer, sizeof(buffer) - 1), 0);
  ::close(fds[0]);
  const pid_t grandchild = std::atoi(buffer);
  ASSERT_GT(grandchild, 0);
  supervisor.stopAll(2000ms);
  EXPECT_TRUE(goneWithin(grandchild, 2000ms));
}

TEST(Supervisor, ChildrenDieWhenTheSupervisorIsKilled) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t daisy = ::fork();
  ASSERT_GE(daisy, 0);
  if (daisy == 0) {
    ::close(fds[0]);
    Supervisor supervisor;
    const pid_t child = supervisor.start({"sleeper", "/bin/sleep", {"30"}, ""});
    [[maybe_unused]] ssize_t n = ::write(fds[1], &child, sizeof(child));
    ::pause();
    ::_exit(0);
  }
  ::close(fds[1]);
  pid_t child = 0;
  ASSERT_EQ(::read(fds[0], &child, sizeof(child)), static_cast<ssize_t>(sizeof(child)));
  ::close(fds[0]);
  EXPECT_FALSE(gone(child));
  ::kill(daisy, SIGKILL);
  int status = 0;
  ::waitpid(daisy, &status, 0);
  EXPECT_TRUE(goneWithin(child, 2000ms)) << "PR_SET_PDEATHSIG did not kill the child";
  if (!gone(child)) ::kill(child, SIGKILL);
}

TEST(Supervisor, DescribesWaitStatus) {
  EXPECT_EQ(describeWaitStatus(0), "exit 0");
  EXPECT_EQ(describeWaitStatus(2 << 8), "exit 2");
  EXPECT_EQ(describeWaitStatus(SIGKILL), "signal 9 (Killed)");
  EXPECT_EQ(commandLine({"x", "/bin/a", {"--b", "c d"}, ""}), "/bin/a --b 'c d'");
}

}  // namespace
}  // namespace daisy::tools
