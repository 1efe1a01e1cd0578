// Child processes for the batch: the items of a local batch, and the Slurm commands (sbatch, squeue,
// sacct). Programs are started with fork + execvp, never through a shell, so no argument needs quoting.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vxp {

struct ProgramResult {
  int exit_code = 0;  // 127: the program could not be started; 128 + N: killed by signal N
  std::string out;    // stdout
  std::string err;    // stderr
};

// Runs argv[0] (looked up in PATH) to completion and captures its output. Throws nothing.
ProgramResult run_program(const std::vector<std::string>& argv);

// Starts argv[0] with stdin and stdout on /dev/null and stderr inherited, in a child that is sent
// SIGTERM if this process dies (so killing a batch stops its conversions). Returns the pid; throws
// vxp::Error (environment) if it cannot fork.
pid_t start_program(const std::vector<std::string>& argv);

struct Finished {
  pid_t pid = -1;
  int exit_code = 0;                 // as in ProgramResult
  std::uint64_t peak_rss_bytes = 0;  // of the child (wait4's ru_maxrss)
};
// Waits for any child started by start_program. With `return_when_interrupted`, a signal that raised the interrupt
// flag (tools/common/interrupt.h) ends the wait early with pid -1.
Finished wait_for_any_program(bool return_when_interrupted = false);

// "exited with code 2", "killed by signal 9 (Killed)".
std::string describe_exit(int exit_code);

// The absolute path of the running executable (/proc/self/exe).
std::filesystem::path this_executable();

}  // namespace vxp
