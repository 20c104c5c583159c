// rtwave: real-time ray tracing on WebGPU, from the command line.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "help_formatter.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/error.h"

namespace {

// lavapipe prints "XDG_RUNTIME_DIR is invalid or not set" at start-up without one; give it a private one.
void ensureRuntimeDir() {
  if (const char* dir = std::getenv("XDG_RUNTIME_DIR"); dir != nullptr && *dir != '\0') return;
  const std::string dir = "/tmp/rtwave-runtime-" + std::to_string(::getuid());
  ::mkdir(dir.c_str(), 0700);
  ::setenv("XDG_RUNTIME_DIR", dir.c_str(), 1);
}

}  // namespace

int main(int argc, char** argv) {
  ensureRuntimeDir();
  CLI::App app{"rtwave: real-time ray tracing on WebGPU (wavefront pipeline)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rtwave " RTWAVE_VERSION, "print rtwave's version and exit");
  app.formatter(std::make_shared<rtwave::cli::HelpFormatter>());
  const std::vector<rtwave::cli::Command> commands = {
      rtwave::cli::addRenderCommand(app),
      rtwave::cli::addBenchCommand(app),
      rtwave::cli::addViewCommand(app),
      rtwave::cli::addInfoCommand(app),
      rtwave::cli::addMergeCommand(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, exit code 2: the contract for wrong options or values; the help to read is the
    // subcommand's where one was given.
    std::string help = "rtwave --help";
    for (const auto& command : commands)
      if (command.app->parsed()) help = "rtwave " + command.app->get_name() + " --help";
    std::cerr << "rtwave: " << e.what() << " (see " << help << ")\n";
    return 2;
  }

  try {
    for (const auto& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const rtwave::gpu::ShaderError& e) {
    // One line per compiler error: "file:line:column: error: text".
    for (rtwave::gpu::ShaderMessage m : e.messages()) {
      m.sourceLine.clear();
      std::cerr << "rtwave: " << rtwave::gpu::formatShaderMessage(m) << "\n";
    }
    return 1;
  } catch (const rtwave::Error& e) {
    std::cerr << "rtwave: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rtwave: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
