#include "status_line.h"

#include <unistd.h>

#include <cstdio>
#include <exception>

namespace rtwave::cli {

namespace {

std::mutex gActiveMutex;
StatusLine* gActive = nullptr;

constexpr auto kQuietFor = std::chrono::seconds(1);
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);
// Where stderr is a log, not a terminal: a plain line when the text changes, else this seldom.
constexpr long kLogEverySeconds = 10;

}  // namespace

StatusLine::StatusLine() : start_(std::chrono::steady_clock::now()), terminal_(::isatty(STDERR_FILENO) == 1) {
  {
    std::lock_guard lock(gActiveMutex);
    gActive = this;
  }
  thread_ = std::thread([this] { run(); });
}

StatusLine::~StatusLine() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    if (!terminal_) {
      if (shown_ && changed_ && std::uncaught_exceptions() == 0) draw();
    } else if (shown_ && std::uncaught_exceptions() > 0) {
      std::fprintf(stderr, "\r%*s\r", int(width_), "");  // the error message takes its place
    } else if (shown_) {
      if (changed_) draw();
      std::fputc('\n', stderr);
    }
  }
  wake_.notify_one();
  thread_.join();
  std::lock_guard lock(gActiveMutex);
  if (gActive == this) gActive = nullptr;
}

void StatusLine::set(std::string text) {
  std::lock_guard lock(mutex_);
  if (text == text_ && detail_.empty()) return;
  text_ = std::move(text);
  detail_.clear();
  changed_ = true;
}

void StatusLine::setDetail(std::string detail) {
  std::lock_guard lock(mutex_);
  if (detail == detail_) return;
  detail_ = std::move(detail);
  changed_ = true;
}

void StatusLine::clear() {
  std::lock_guard active(gActiveMutex);
  if (gActive == nullptr) return;
  std::lock_guard lock(gActive->mutex_);
  if (!gActive->terminal_ || !gActive->shown_ || gActive->width_ == 0) return;
  std::fprintf(stderr, "\r%*s\r", int(gActive->width_), "");
  gActive->width_ = 0;
  gActive->changed_ = true;
}

void StatusLine::run() {
  std::unique_lock lock(mutex_);
  if (wake_.wait_for(lock, kQuietFor, [this] { return stop_; })) return;
  while (!stop_) {
    const long second = long(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
    if (changed_ || second != drawnSecond_) draw();
    wake_.wait_for(lock, kRedrawEvery, [this] { return stop_; });
  }
}

void StatusLine::draw() {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char elapsed[32];
  drawnSecond_ = long(seconds);
  std::snprintf(elapsed, sizeof elapsed, "[%ld s] ", drawnSecond_);
  const std::string line = elapsed + text_ + (detail_.empty() ? "" : " | " + detail_);
  if (!terminal_) {
    if (text_ == loggedText_ && drawnSecond_ - loggedSecond_ < kLogEverySeconds) return;
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
    loggedText_ = text_;
    loggedSecond_ = drawnSecond_;
    shown_ = true;
    changed_ = false;
    return;
  }
  // Pad over what was there, so a shorter line leaves nothing behind.
  std::fprintf(stderr, "\r%s%*s", line.c_str(), int(width_ > line.size() ? width_ - line.size() : 0), "");
  std::fflush(stderr);
  width_ = line.size();
  shown_ = true;
  changed_ = false;
}

}  // namespace rtwave::cli
