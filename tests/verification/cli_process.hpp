#pragma once
// Runs the real `ibdem` executable for the command-line tests: in a working directory of the
// test's choosing, stdout and stderr captured in files, waited for or signalled at will.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace ibdem::test {

namespace fs = std::filesystem;
using json = nlohmann::json;

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

inline std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string line; std::getline(ss, line);) out.push_back(line);
  return out;
}

// A fresh directory under the system temporary directory, removed with its contents at the end.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ibdem-test-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

struct ExitStatus {
  int code = -1;    // exit code, -1 if killed by a signal
  int signal = 0;   // the signal that killed it, 0 if it exited
};

// One child process of the executable. Its output goes to files in `io_dir`.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& io_dir)
      : out_(io_dir / "stdout.txt"), err_(io_dir / "stderr.txt") {
    std::vector<std::string> argv{IBDEM_EXECUTABLE};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      // Child: only async-signal-safe calls until exec.
      if (::chdir(cwd.c_str()) != 0) ::_exit(125);
      const int o = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o < 0 || e < 0) ::_exit(125);
      ::dup2(o, STDOUT_FILENO);
      ::dup2(e, STDERR_FILENO);
      ::close(o);
      ::close(e);
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void signal(int sig) const { ::kill(pid_, sig); }

  // Waits at most `timeout`; kills the child (and fails the wait) if it takes longer.
  ExitStatus wait(std::chrono::milliseconds timeout = std::chrono::minutes(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int st = 0;
    for (;;) {
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) break;
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        reaped_ = true;
        throw std::runtime_error("ibdem did not finish in time");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    reaped_ = true;
    ExitStatus s;
    if (WIFEXITED(st)) s.code = WEXITSTATUS(st);
    if (WIFSIGNALED(st)) s.signal = WTERMSIG(st);
    return s;
  }

  std::string out() const { return read_text(out_); }
  std::string err() const { return read_text(err_); }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  fs::path out_, err_;
};

struct RunResult {
  ExitStatus status;
  std::string out, err;
};

// Runs `ibdem ARGS...` in `cwd` to completion.
inline RunResult run_ibdem(const std::vector<std::string>& args, const fs::path& cwd,
                           std::chrono::milliseconds timeout = std::chrono::minutes(5)) {
  fs::create_directories(cwd / ".io");
  Child c(args, cwd, cwd / ".io");
  RunResult r;
  r.status = c.wait(timeout);
  r.out = c.out();
  r.err = c.err();
  return r;
}

inline json source_case(const std::string& file) {
  return json::parse(read_text(fs::path(IBDEM_SOURCE_DIR) / "verification" / "cases" / file));
}

// The summary without its performance section (wall time and MLUPS differ from run to run).
inline std::string summary_without_performance(const fs::path& summary_file) {
  json s = json::parse(read_text(summary_file));
  s.erase("performance");
  return s.dump(1);
}

}  // namespace ibdem::test
