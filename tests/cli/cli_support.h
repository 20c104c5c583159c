// What the CLI tests share: running the tool as a user does, a scratch folder per test, reading its outputs.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#ifndef RTWAVE_CLI
#error "RTWAVE_CLI (the path of the rtwave binary) is set by tests/CMakeLists.txt"
#endif

namespace rtwave {

namespace fs = std::filesystem;

struct Result {
  int exitCode;
  std::string output;  // stdout and stderr together
};

// Runs the tool with `args`; `prefix` goes before it on the command line (a `timeout`).
inline Result run(const std::string& args, const std::string& prefix = "") {
  const std::string command = prefix + std::string(RTWAVE_CLI) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  Result r{-1, {}};
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), pipe.get())) r.output.append(buf.data(), n);
  const int status = pclose(pipe.release());
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rtwave-cli-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

inline std::string readAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The lines of output that are not Dawn's or the Vulkan loader's own warnings.
inline size_t ownLines(const std::string& out) {
  size_t n = 0, start = 0;
  while (start < out.size()) {
    const size_t end = out.find('\n', start);
    std::string line = out.substr(start, end == std::string::npos ? std::string::npos : end - start);
    // As a terminal shows it: a status line drawn and cleared with carriage returns (a slow host,
    // such as a sanitized build, reaches the first second) leaves only what follows the last one.
    if (const size_t cr = line.rfind('\r'); cr != std::string::npos) line.erase(0, cr + 1);
    if (line.rfind("rtwave:", 0) == 0) ++n;
    start = end == std::string::npos ? out.size() : end + 1;
  }
  return n;
}

// A little-endian PFM, rows top to bottom: "PF" (3 channels) or "Pf" (1), as `channels` says.
inline std::vector<float> readPfm(const std::string& file, int& w, int& h, int channels = 3) {
  std::ifstream in(file, std::ios::binary);
  std::string magic;
  float scale = 0;
  in >> magic >> w >> h >> scale;
  in.get();
  std::vector<float> rows(size_t(w) * h * channels);
  in.read(reinterpret_cast<char*>(rows.data()), std::streamsize(rows.size() * 4));
  if (magic != (channels == 3 ? "PF" : "Pf") || scale >= 0 || !in) return {};
  std::vector<float> topDown(rows.size());
  const size_t row = size_t(w) * channels;
  for (int y = 0; y < h; ++y) std::memcpy(&topDown[size_t(y) * row], &rows[size_t(h - 1 - y) * row], row * 4);
  return topDown;
}

}  // namespace rtwave
