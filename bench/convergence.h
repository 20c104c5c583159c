// rtwave-bench's convergence section (SPEC §10): image error at equal samples for the samplers, the
// light selection and the denoiser, each against a reference rendered in the same run.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "rtwave/gpu/device.h"

namespace rtwave::bench {

// Appends a Markdown section to `md` and its figures to results["convergence"]. `quick`: references
// of 256 samples instead of 1024.
void convergence(const gpu::Device& device, bool quick, std::ostream& md, nlohmann::json& results);

}  // namespace rtwave::bench
