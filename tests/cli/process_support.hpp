#pragma once
// What the command-line tests that run robocoop processes share: a scratch folder, a child
// process of the built binary with its output in a file, and serve-sim's port.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace process_support {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// `name` in a folder of this test process's own (`prefix` and its pid).
inline fs::path scratch(const std::string& prefix, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (prefix + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child process running the robocoop binary, its output to a file; killed if still running
// when it goes.
class Process {
 public:
  Process(const std::vector<std::string>& args, fs::path log) : log_(std::move(log)) {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::FILE* out = std::fopen(log_.c_str(), "w");
      if (out) {
        ::dup2(::fileno(out), 1);
        ::dup2(::fileno(out), 2);
      }
      std::vector<char*> argv;
      std::string binary = ROBOCOOP_BINARY;
      argv.push_back(binary.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // The exit status, waiting at most `limit`; nullopt if it is still running.
  std::optional<int> wait(std::chrono::duration<double> limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (!status_) {
      int raw = 0;
      if (::waitpid(pid_, &raw, WNOHANG) == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
        break;
      }
      if (std::chrono::steady_clock::now() > until) break;
      std::this_thread::sleep_for(10ms);
    }
    return status_;
  }
  void kill_hard() {
    ::kill(pid_, SIGKILL);
    wait(5s);
  }
  std::string output() const { return read_file(log_); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// serve-sim on a free port: the port it printed, 0 if it printed none within 5 s.
inline std::uint16_t wait_for_port(const Process& p) {
  const std::regex listening("listening on ws://127\\.0\\.0\\.1:([0-9]+)");
  for (int k = 0; k < 500; ++k) {
    std::smatch m;
    const std::string out = p.output();
    if (std::regex_search(out, m, listening)) return static_cast<std::uint16_t>(std::stoi(m[1]));
    std::this_thread::sleep_for(10ms);
  }
  return 0;
}

}  // namespace process_support
