// The examples' command lines: positional arguments with defaults, --help, and a clear message for
// anything else. Kept to a header so each example stays one readable main.cpp.
#pragma once

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace example {

class Args {
 public:
  // `usage` is printed for --help (exit 0) and after a wrong argument (exit 2).
  Args(int argc, char** argv, std::string usage, size_t maxPositional) : usage_(std::move(usage)) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "-h" || a == "--help") {
        std::printf("%s", usage_.c_str());
        std::exit(0);
      }
      if (a.size() > 1 && a[0] == '-' && (a[1] < '0' || a[1] > '9')) fail("unknown option " + a);
      positional_.push_back(a);
    }
    if (positional_.size() > maxPositional) fail("too many arguments");
  }

  [[nodiscard]] std::string text(size_t index, const std::string& fallback) const {
    return index < positional_.size() ? positional_[index] : fallback;
  }

  // An output file whose extension is one of `extensions` (".png", ...), compared without case.
  [[nodiscard]] std::string output(size_t index, const std::string& fallback, const std::vector<std::string>& extensions) const {
    const std::string file = text(index, fallback);
    std::string lower = file;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    std::string list;
    for (const std::string& e : extensions) {
      if (lower.size() > e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0) return file;
      list += (list.empty() ? "" : " or ") + e;
    }
    fail("the output \"" + file + "\" must end in " + list);
  }

  // A whole number in [lo, hi]; anything else is a usage error.
  [[nodiscard]] int number(size_t index, int fallback, int lo, int hi, const char* what) const {
    if (index >= positional_.size()) return fallback;
    const std::string& s = positional_[index];
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < lo || v > hi)
      fail(std::string(what) + " must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not \"" + s + "\"");
    return int(v);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    std::fprintf(stderr, "%s\n%s", message.c_str(), usage_.c_str());
    std::exit(2);
  }

  std::string usage_;
  std::vector<std::string> positional_;
};

}  // namespace example
