#pragma once
// Helpers for the checkpoint / resume / eval / export tests.
#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_util.hpp"

namespace ss::test {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

// metrics.csv without the wall-time columns (wall_seconds, train/fps): one string per row.
inline std::vector<std::string> metrics_without_wall_time(const std::filesystem::path& run) {
  const auto lines = split(read_text(run / "metrics.csv"), '\n');
  std::vector<std::string> rows;
  if (lines.empty()) return rows;
  const auto header = split(lines[0], ',');
  for (const auto& line : lines) {
    const auto cells = split(line, ',');
    std::string kept;
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == "wall_seconds" || header[i] == "train/fps") continue;
      kept += (i < cells.size() ? cells[i] : std::string("<missing>")) + ",";
    }
    rows.push_back(kept);
  }
  return rows;
}

inline std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " ";
  return s;
}

inline CommandResult train(const std::filesystem::path& out, const std::vector<std::string>& keys) {
  return run_command(safesac() + "train --out " + out.string() + " train.progress=off " + join(keys));
}

// Starts `safesac train ...` as a child process (stdout/stderr to `log`); returns its pid.
inline pid_t spawn_train(const std::vector<std::string>& args, const std::filesystem::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<std::string> all = {SAFESAC_BINARY, "train"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(SAFESAC_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace ss::test
