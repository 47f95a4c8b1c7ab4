#include "scenarios/studies/child_runs.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

namespace {
// Starts `args` (the executable first) as a child process with stdout and stderr appended to `log`
// and OMP_NUM_THREADS = omp_threads; returns its process id.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, int omp_threads) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "a", stdout);  // a resumed run appends to its log
    if (f) ::dup2(::fileno(stdout), 2);
    ::setenv("OMP_NUM_THREADS", std::to_string(omp_threads).c_str(), 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}
}  // namespace

std::vector<std::string> child_run_args(const fs::path& scenario_file, const fs::path& out_dir,
                                        const ScenarioOverrides& o, bool quiet) {
  std::vector<std::string> a{"run", fs::absolute(scenario_file).string(), "--out", out_dir.string()};
  if (quiet) a.push_back("--quiet");
  const std::vector<std::string> flags = override_args(o);
  a.insert(a.end(), flags.begin(), flags.end());
  return a;
}

int parallel_runs(int jobs) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return jobs > 0 ? jobs : std::max(1, cores / 2);
}

int run_vgdr_children(const fs::path& exe, const std::vector<std::vector<std::string>>& args,
                      const std::vector<fs::path>& logs, int parallel, bool quiet, int* stopped) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  parallel = std::max(1, parallel);
  const int omp = std::max(1, cores / parallel);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0;
  int failures = 0;
  while (done < args.size()) {
    while (next < args.size() && static_cast<int>(running.size()) < parallel) {
      std::vector<std::string> full{exe.string()};
      full.insert(full.end(), args[next].begin(), args[next].end());
      running[spawn(full, logs[next], omp)] = next;
      if (!quiet) std::cerr << "vgdr: started " << logs[next].stem().string() << " (log: " << logs[next].string() << ")\n";
      ++next;
    }
    int status = 0;
    const pid_t pid = ::wait(&status);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    const bool stopped_here = stopped && WIFEXITED(status) && WEXITSTATUS(status) == 3;
    if (stopped_here) {
      ++*stopped;
      if (!quiet) std::cerr << "vgdr: stopped " << logs[it->second].stem().string() << " with a checkpoint\n";
    } else if (!ok) {
      ++failures;
      std::cerr << "vgdr: run " << logs[it->second].stem().string() << " failed; see " << logs[it->second].string() << '\n';
    } else if (!quiet) {
      std::cerr << "vgdr: finished " << logs[it->second].stem().string() << " (" << done + 1 << "/" << args.size() << ")\n";
    }
    running.erase(it);
    ++done;
  }
  return failures;
}

}  // namespace vgdr::scenarios
