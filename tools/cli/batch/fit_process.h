#pragma once

// The `wavefit fit` child processes of `wavefit batch`: starting one, waiting for it, and saying
// why it failed. POSIX only (fork, exec of /proc/self/exe, waitpid).

#include <sys/types.h>

#include <string>
#include <vector>

namespace wavefit::tools::batch {

/// Runs this same program (so a batch never mixes versions) with `args` (args[0] the program
/// name) and stdout and stderr on `output_fd`, stdin from /dev/null. The child dies with the
/// batch: a killed batch leaves no fit running on. @returns the child's pid, or -1 with `error`.
pid_t Spawn(const std::vector<std::string>& args, int output_fd, std::string* error);

/// waitpid(pid, status, 0), retried when a signal interrupts it.
int WaitFor(pid_t pid, int* status);

/// How a child ended: "exited with status N", "killed by signal N (Name)".
std::string ExitDescription(int status);

/// The fit's own one-line error from its log `log_path`, else how it ended.
std::string FailureReason(const std::string& log_path, int status);

/// The hash a fit with these arguments would write, from `wavefit fit ... --print_options_hash`;
/// empty when it cannot say (the fit itself will then report why).
std::string CurrentOptionsHash(std::vector<std::string> args);

}  // namespace wavefit::tools::batch
