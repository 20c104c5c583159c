// The rtwave tool's sub-commands. Each registers its options on the parent app and returns the
// function that runs it; that function returns the process exit code.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace rtwave::cli {

using Run = std::function<int()>;

struct Command {
  CLI::App* app;  // the sub-command, parsed() once chosen
  Run run;
};

Command addInfoCommand(CLI::App& app);
Command addRenderCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addViewCommand(CLI::App& app);
Command addMergeCommand(CLI::App& app);

}  // namespace rtwave::cli
