#include "granflow/run/child_run.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <map>

#include "granflow/core/error.hpp"

namespace granflow {

namespace {

/// This executable's path, resolved at the study's start: a rebuild during a long study
/// replaces the file, after which /proc/self/exe has no path any more.
const std::string& own_path() {
  static const std::string path = std::filesystem::canonical("/proc/self/exe").string();
  return path;
}

pid_t spawn(const ChildRun& run) {
  const std::string& exe = own_path();
  std::vector<std::string> args = {exe};
  if (run.ranks > 1) args = {"mpirun", "-np", std::to_string(run.ranks), exe};
  args.insert(args.end(), run.args.begin(), run.args.end());
  const pid_t pid = fork();
  if (pid < 0) throw RunError("cannot start a child run (fork failed)");
  if (pid == 0) {
    const int fd = open(run.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // A plain child runs this very image, even if the file was rebuilt since the study began:
    // one binary for every run of a study. mpirun needs a path: the file as it is now.
    if (run.ranks > 1)
      execvp(argv[0], argv.data());
    else
      execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

void run_children(std::vector<ChildRun>& runs, int parallel) {
  parallel = std::max(1, parallel);
  own_path();  // now, while the executable's file is the one running
  std::map<pid_t, std::size_t> active;
  std::size_t next = 0;
  while (next < runs.size() || !active.empty()) {
    while (next < runs.size() && static_cast<int>(active.size()) < parallel) {
      active[spawn(runs[next])] = next;
      ++next;
    }
    int status = 0;
    const pid_t done = waitpid(-1, &status, 0);
    if (done < 0) throw RunError("lost track of a child run (waitpid failed)");
    const auto it = active.find(done);
    if (it == active.end()) continue;
    runs[it->second].exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    active.erase(it);
  }
}

}  // namespace granflow
