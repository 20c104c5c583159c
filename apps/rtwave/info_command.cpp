// rtwave info: the adapter (name, vendor, backend, type), its features and limits, and what the
// device rtwave creates on it gets.
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "gpu/device.h"
#include "gpu/limits.h"
#include "gpu/strings.h"

namespace rtwave::cli {

namespace {

void printInfo(const gpu::Device& device) {
  const gpu::AdapterInfo& a = device.adapterInfo();
  std::cout << "adapter:      " << a.name() << "\n"
            << "vendor:       " << a.vendor << " (0x" << std::hex << a.vendorId << ")" << std::dec << "\n"
            << "architecture: " << a.architecture << "\n"
            << "device:       " << a.device << " (0x" << std::hex << a.deviceId << ")" << std::dec << "\n"
            << "description:  " << a.description << "\n"
            << "backend:      " << gpu::backendName(a.backend) << "\n"
            << "type:         " << gpu::adapterTypeName(a.type) << "\n"
            << "subgroups:    " << a.subgroupMinSize << ".." << a.subgroupMaxSize << "\n";
  std::cout << "features (adapter):\n";
  for (WGPUFeatureName f : device.adapterFeatures())
    std::cout << "  " << gpu::featureName(f) << (device.hasFeature(f) ? "  [enabled]" : "") << "\n";
  std::cout << "limits (adapter / device):\n";
  const WGPULimits& al = device.adapterLimits();
  const WGPULimits& dl = device.limits();
#define RTWAVE_PRINT(type, field) \
  std::cout << "  " << std::left << std::setw(44) << #field << std::right << std::setw(12) << al.field \
            << " / " << dl.field << "\n";
  RTWAVE_WGPU_LIMITS(RTWAVE_PRINT)
#undef RTWAVE_PRINT
  for (const std::string& note : device.limitNotes()) std::cout << "note: " << note << "\n";
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("info", "Print the WebGPU adapter, its features and its limits");
  auto adapter = std::make_shared<std::string>();
  cmd->add_option("--adapter", *adapter,
                  "cpu, gpu, or a substring of the adapter name (default: $RTWAVE_ADAPTER, else a GPU "
                  "if present, else the CPU adapter)")
      ->option_text("cpu|gpu|NAME");
  return {cmd, [adapter] {
            gpu::DeviceOptions options;
            options.adapter = *adapter;
            printInfo(gpu::Device::create(options));
            return 0;
          }};
}

}  // namespace rtwave::cli
