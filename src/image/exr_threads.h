// OpenEXR compresses and decompresses a file's chunks on its global thread pool, which is empty
// unless set: every reader and writer here uses one thread per core (a merge of 16 4K parts decodes
// 6 GB of ZIP-compressed sums).
#pragma once

#include <ImfThreading.h>

#include <algorithm>
#include <mutex>
#include <thread>

namespace rtwave {

inline void useExrThreads() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency()))); });
}

}  // namespace rtwave
