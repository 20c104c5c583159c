// One line of stderr saying what a long command is doing: loading, compiling, which stage of which
// frame, how many samples. It appears once the command has run for a second (short commands stay
// quiet), then moves as the work does, redrawn at most ten times a second from its own thread, so
// it moves even while the main thread waits inside the driver (pipeline compilation, a long frame).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace rtwave::cli {

class StatusLine {
 public:
  StatusLine();
  // Where stderr is not a terminal (a CI log, a file) the line is printed as plain lines instead: one
  // when the text changes, and every 10 s while it does not.
  ~StatusLine();  // ends the line (a newline) if it was shown; blanks it when an exception unwinds
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;

  // The line is `text`, then " | " and `detail` when there is one; set() clears the detail.
  void set(std::string text);
  void setDetail(std::string detail);
  // Takes the line off the screen so that a message can be printed in its place; the next change
  // draws it again. Safe to call with no status line alive.
  static void clear();

 private:
  void run();
  void draw();  // with mutex_ held

  std::mutex mutex_;
  std::condition_variable wake_;
  std::string text_, detail_;
  bool changed_ = false, shown_ = false, stop_ = false;
  long drawnSecond_ = -1;  // the elapsed seconds on screen: redrawn each second while a stage runs
  size_t width_ = 0;  // of what is on screen, to blank it
  std::chrono::steady_clock::time_point start_;
  bool terminal_;  // stderr is a terminal: one line redrawn in place; else plain lines, as a log wants
  std::string loggedText_;  // what the last plain line said, and when
  long loggedSecond_ = 0;
  std::thread thread_;
};

}  // namespace rtwave::cli
