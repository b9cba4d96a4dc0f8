#pragma once
// Runs a test body in a forked child process (tests only): for tests that change process-wide
// state the rest of the suite must not see, such as entering a network namespace of their own.

#include <sys/wait.h>
#include <unistd.h>

namespace mbemu::test {

/// The exit status of `body` run in a child process, or -1 when the child did not exit normally
/// (or could not be made).
inline int exit_status_in_child(int (*body)()) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) ::_exit(body());
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

}  // namespace mbemu::test
