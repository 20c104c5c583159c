#include "slow_notice.h"

#include <cstdio>

namespace rtwave::cli {

SlowNotice::SlowNotice(std::string message, std::chrono::milliseconds delay)
    : thread_([this, message = std::move(message), delay] {
        std::unique_lock lock(mutex_);
        if (!finished_.wait_for(lock, delay, [this] { return done_; })) std::fprintf(stderr, "rtwave: %s\n", message.c_str());
      }) {}

SlowNotice::~SlowNotice() {
  {
    std::lock_guard lock(mutex_);
    done_ = true;
  }
  finished_.notify_one();
  thread_.join();
}

}  // namespace rtwave::cli
