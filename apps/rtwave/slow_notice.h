// Feedback for work that cannot report progress: pipeline compilation blocks inside the driver, and
// on lavapipe a large program takes many seconds.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace rtwave::cli {

// Prints `message` as one line of stderr if the scope is still running after `delay`.
class SlowNotice {
 public:
  explicit SlowNotice(std::string message, std::chrono::milliseconds delay = std::chrono::seconds(2));
  ~SlowNotice();
  SlowNotice(const SlowNotice&) = delete;
  SlowNotice& operator=(const SlowNotice&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable finished_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace rtwave::cli
