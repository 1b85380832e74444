#pragma once
// Starting processes for bpe-launch: the supervised processes of a run (own process group, log
// file) and short helper commands whose output is wanted (ip, nft).

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace bpe::launch {

/// Starts argv[0] (a path) with stdin from /dev/null, in its own process group, default signal
/// dispositions and an empty mask. stdout and stderr go to `log` (appended if `append`), or only
/// stderr when `stdout_to_terminal`. @throws std::runtime_error if it cannot be started.
pid_t spawn_supervised(const std::vector<std::string>& argv, const std::filesystem::path& log,
                       bool append, bool stdout_to_terminal);

struct CommandResult {
  int status = -1;     ///< waitpid status
  std::string output;  ///< stdout and stderr together
  bool ok() const;     ///< exited 0
};

/// Runs argv (argv[0] a path) to its end with `input` on stdin; stdout and stderr captured.
/// @throws std::runtime_error if it cannot be started.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& input = "");

/// The command line as one string, for messages.
std::string join_command(const std::vector<std::string>& argv);

/// An executable named `name` in PATH, /usr/sbin or /sbin; empty if none.
std::string find_in_path(const std::string& name);

}  // namespace bpe::launch
