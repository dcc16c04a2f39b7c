#pragma once
// Diagnostics (progress, warnings, what was resumed or skipped, timings) through one spdlog logger
// that main() makes and hands to the commands (no global registry). stderr shows what the level
// lets through (--quiet: warnings and errors; -v: debug; --log-level); a command's -o folder gets
// interplay.log with every line at debug level, timestamps and a header (the command line, the
// code, the machine), appended across sittings. Results go to stdout, never through here. spdlog
// stays inside log.cpp, so the commands compile without its headers.

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

namespace interplay::app {

enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kOff };
/// trace, debug, info, warn, error, off; std::runtime_error for anything else.
LogLevel parse_log_level(const std::string& name);

class Log {
 public:
  Log();
  ~Log();
  Log(const Log&) = delete;
  Log& operator=(const Log&) = delete;

  /// The stderr threshold (the folder's file always takes debug and above).
  void set_level(LogLevel level);
  LogLevel level() const { return level_; }
  /// The command line, for the folders' headers.
  void set_command_line(int argc, char** argv);
  /// Opens DIR/interplay.log (appending; the folder must exist) and writes the header: the time,
  /// the command line, the code and the machine. `note` (e.g. "resumed from the checkpoint at
  /// episode 40") is logged right after it. Only the first folder of a process is opened.
  /// `threads`: what this command runs on ("2 workers", "1 torch thread"), for the machine line.
  void open_folder(const std::filesystem::path& dir, const std::string& threads, const std::string& note = "");
  /// Where the file is ("" when none).
  std::string file() const;

  void trace(const std::string& message);
  void debug(const std::string& message);
  void info(const std::string& message);
  void warn(const std::string& message);
  /// One line, "interplay: error: MESSAGE" on stderr (whatever the level but off), and in the file.
  void error(const std::string& message);
  /// The file only (debug level): what stderr shows in place (a progress line).
  void to_file(const std::string& message);

  /// Progress on stderr updates in place: stderr is a terminal and the level shows info.
  bool live() const;
  /// Writes `line` over the current progress line on a terminal (no newline; live() only).
  void live_line(const std::string& line);
  /// Ends a live line with a newline (when one is open).
  void end_live_line();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LogLevel level_ = LogLevel::kInfo;
};

/// The progress of a long loop of `total` items: on a terminal one line updated in place with the
/// rate and an ETA; otherwise one info line every `interval_s` seconds (and at the end). Every
/// update goes to the folder's file at most once per `interval_s` too.
class Progress {
 public:
  Progress(Log& log, std::string what, std::size_t total, double interval_s = 10.0);
  ~Progress();
  void update(std::size_t done, const std::string& detail = "");
  /// The final line (the time taken), once.
  void finish();

 private:
  std::string line(std::size_t done, const std::string& detail) const;
  Log& log_;
  std::string what_;
  std::size_t total_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool finished_ = false;
  std::size_t done_ = 0;
};

}  // namespace interplay::app
