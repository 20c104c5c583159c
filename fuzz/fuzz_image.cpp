// libFuzzer harness: image bytes through rtwave's decoder (image/image_decode.h), as a texture and as
// an environment map. A crash, a sanitizer report, a hang (stb's HDR decoder loops forever on a run of
// length 0) or an allocation past the decode limits is a finding; ImageDecodeError is the answer.
#include <cstddef>
#include <cstdint>

#include "image/image_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> bytes(data, size);
  try {
    rtwave::ImageBudget budget;
    (void)rtwave::decodeImage(bytes, budget, "fuzz");
  } catch (const rtwave::ImageDecodeError&) {
  }
  try {
    (void)rtwave::decodeHdrImage(bytes, "fuzz");
  } catch (const rtwave::ImageDecodeError&) {
  }
  return 0;
}
