// --help without CLI11's type noise: "--max-depth D" instead of "--max-depth UINT:INT in [0 - 64]=0".
// An option shows its placeholder (option_text, else VALUE, or its choices), then "=default" if it
// has one; ranges and meanings are in the descriptions, in words.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace rtwave::cli {

class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    if (opt->get_positional()) return opt->get_required() ? " REQUIRED" : "";  // its name says what it is
    std::string placeholder = opt->get_option_text();
    const std::string type = opt->get_type_name();
    if (placeholder.empty() && (opt->get_type_size() == 0 || type.empty())) return {};  // a flag
    if (placeholder.empty()) {
      const size_t choices = type.find(":{");
      placeholder = choices != std::string::npos ? type.substr(choices + 1) : "VALUE";
    }
    std::string out = " " + placeholder;
    if (!opt->get_default_str().empty()) out += "=" + opt->get_default_str();
    if (opt->get_required()) out += " REQUIRED";
    return out;
  }
};

}  // namespace rtwave::cli
