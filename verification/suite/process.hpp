#pragma once
// Runs a program without a shell (so that no case string is ever interpreted as a command) and
// optionally captures its standard output.

#include <string>
#include <vector>

namespace ibdem {

struct ProcessResult {
  int exit_code = -1;
  std::string output;
};

ProcessResult run_process(const std::vector<std::string>& argv, bool capture_stdout);

}  // namespace ibdem
