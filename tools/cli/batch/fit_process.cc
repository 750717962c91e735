#include "tools/cli/batch/fit_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/io/csv.h"

namespace wavefit::tools::batch {

pid_t Spawn(const std::vector<std::string>& args, int output_fd, std::string* error) {
  std::vector<char*> argv;
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("cannot start wavefit fit: ") + std::strerror(errno);
    return -1;
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(126);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(output_fd, 1);
    ::dup2(output_fd, 2);
    ::execv("/proc/self/exe", argv.data());
    const std::string message = std::string("wavefit batch: error: cannot run /proc/self/exe: ") + std::strerror(errno) + "\n";
    if (::write(2, message.data(), message.size()) < 0) {
    }
    ::_exit(127);
  }
  return pid;
}

int WaitFor(pid_t pid, int* status) {
  while (true) {
    const pid_t done = ::waitpid(pid, status, 0);
    if (done >= 0 || errno != EINTR) return done;
  }
}

std::string ExitDescription(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int signal = WTERMSIG(status);
    const char* name = ::strsignal(signal);
    return "killed by signal " + std::to_string(signal) + (name != nullptr ? std::string(" (") + name + ")" : "");
  }
  return "ended with status " + std::to_string(status);
}

std::string FailureReason(const std::string& log_path, int status) {
  std::ifstream log(log_path);
  std::string line, reason;
  const std::string kMarker = "error: ";
  while (std::getline(log, line)) {
    const size_t at = line.find(kMarker);
    if (at != std::string::npos && line.rfind("wavefit ", 0) == 0) reason = io::Trim(line.substr(at + kMarker.size()));
  }
  const std::string how = ExitDescription(status);
  if (reason.empty()) return "wavefit fit " + how + " (log: " + log_path + ")";
  return WIFSIGNALED(status) ? reason + " (" + how + ")" : reason;
}

std::string CurrentOptionsHash(std::vector<std::string> args) {
  args.push_back("--print_options_hash");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return "";
  std::string error;
  const pid_t pid = Spawn(args, fds[1], &error);
  ::close(fds[1]);
  std::string output;
  char buffer[256];
  ssize_t n;
  while (pid > 0 && ((n = ::read(fds[0], buffer, sizeof(buffer))) > 0 || (n < 0 && errno == EINTR))) {
    if (n > 0) output.append(buffer, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  if (pid <= 0 || WaitFor(pid, &status) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return "";
  // The hash is the last line; anything before it (a warning) is not.
  output = io::Trim(output);
  output = io::Trim(output.substr(output.find_last_of('\n') == std::string::npos ? 0 : output.find_last_of('\n') + 1));
  return output.size() == 16 && output.find_first_not_of("0123456789abcdef") == std::string::npos ? output : "";
}

}  // namespace wavefit::tools::batch
