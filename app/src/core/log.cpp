#include "core/log.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <thread>

#include "interplay/predictor/kernel_set.hpp"
#include "core/version.hpp"

namespace interplay::app {

namespace {
spdlog::level::level_enum to_spdlog(LogLevel l) {
  switch (l) {
    case LogLevel::kTrace: return spdlog::level::trace;
    case LogLevel::kDebug: return spdlog::level::debug;
    case LogLevel::kInfo: return spdlog::level::info;
    case LogLevel::kWarn: return spdlog::level::warn;
    case LogLevel::kError: return spdlog::level::err;
    case LogLevel::kOff: break;
  }
  return spdlog::level::off;
}
}  // namespace

LogLevel parse_log_level(const std::string& n) {
  if (n == "trace") return LogLevel::kTrace;
  if (n == "debug") return LogLevel::kDebug;
  if (n == "info") return LogLevel::kInfo;
  if (n == "warn" || n == "warning") return LogLevel::kWarn;
  if (n == "error") return LogLevel::kError;
  if (n == "off") return LogLevel::kOff;
  throw std::runtime_error("--log-level: expected trace, debug, info, warn, error or off, got \"" + n + "\"");
}

struct Log::Impl {
  std::shared_ptr<spdlog::sinks::stderr_sink_mt> err = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
  std::string file_name;
  std::shared_ptr<spdlog::logger> logger;
  std::string command_line;
  bool live_open = false;
};

Log::Log() : impl_(std::make_unique<Impl>()) {
  impl_->err->set_pattern("%v");  // stderr: the message as it is (errors are "interplay: error: ...")
  impl_->err->set_level(spdlog::level::info);
  // Not registered with spdlog's registry: this logger belongs to the process's main().
  impl_->logger = std::make_shared<spdlog::logger>("interplay", impl_->err);
  impl_->logger->set_level(spdlog::level::trace);
  impl_->logger->flush_on(spdlog::level::trace);  // a killed run loses no line already logged
}

Log::~Log() = default;

void Log::set_level(LogLevel level) {
  level_ = level;
  impl_->err->set_level(to_spdlog(level));
}

void Log::set_command_line(int argc, char** argv) {
  impl_->command_line.clear();
  for (int i = 0; i < argc; ++i) {
    if (i) impl_->command_line += ' ';
    impl_->command_line += argv[i];
  }
}

void Log::open_folder(const std::filesystem::path& dir, const std::string& threads, const std::string& note) {
  if (impl_->file) return;
  const std::string f = (dir / "interplay.log").string();
  try {
    impl_->file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(f, false);
  } catch (const spdlog::spdlog_ex& e) {
    throw std::runtime_error(f + ": cannot open the log: " + e.what());
  }
  impl_->file->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  impl_->file->set_level(spdlog::level::debug);
  impl_->file_name = f;
  impl_->logger->sinks().push_back(impl_->file);
  to_file("---- " + impl_->command_line);
  to_file("code: " + code_text());
  to_file("machine: " + predictor::cpu_model() + ", kernel set " + predictor::kernel_set_name(predictor::default_kernel_set()) + ", " +
          std::to_string(std::max(1u, std::thread::hardware_concurrency())) + " cores; this run: " + threads);
  if (!note.empty()) debug(note);  // stderr shows it with -v only: an error right after stays one line
}

std::string Log::file() const { return impl_->file_name; }

void Log::trace(const std::string& m) {
  end_live_line();
  impl_->logger->trace(m);
}
void Log::debug(const std::string& m) {
  end_live_line();
  impl_->logger->debug(m);
}
void Log::info(const std::string& m) {
  end_live_line();
  impl_->logger->info(m);
}
void Log::warn(const std::string& m) {
  end_live_line();
  std::string line = "interplay: warning: ";
  line += m;
  impl_->logger->warn(line);
}
void Log::error(const std::string& m) {
  end_live_line();
  std::string line = "interplay: error: ";
  line += m;
  impl_->logger->error(line);
}

void Log::to_file(const std::string& m) {
  if (impl_->file) impl_->file->log(spdlog::details::log_msg(impl_->logger->name(), spdlog::level::debug, m));
}

bool Log::live() const { return level_ <= LogLevel::kInfo && isatty(2); }

void Log::live_line(const std::string& line) {
  if (!live()) return;
  std::fprintf(stderr, "\r%s\033[K", line.c_str());
  std::fflush(stderr);
  impl_->live_open = true;
}

void Log::end_live_line() {
  if (!impl_->live_open) return;
  std::fprintf(stderr, "\n");
  impl_->live_open = false;
}

Progress::Progress(Log& log, std::string what, std::size_t total, double interval_s)
    : log_(log), what_(std::move(what)), total_(total), interval_s_(interval_s), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { log_.end_live_line(); }

std::string Progress::line(std::size_t done, const std::string& detail) const {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = t > 0 ? static_cast<double>(done) / t : 0.0;
  char b[256];
  const int width = 24;
  const int filled = total_ > 0 ? static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total_)) : 0;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(static_cast<std::size_t>(width), '.');
  const double eta = rate > 0 && total_ > done ? static_cast<double>(total_ - done) / rate : 0.0;
  std::snprintf(b, sizeof b, "[%s] [%s] %zu/%zu, %.2f/s, %.0f s, ETA %.0f s", what_.c_str(), bar.c_str(), done, total_, rate, t, eta);
  std::string out(b);
  if (!detail.empty()) {
    out += ", ";
    out += detail;
  }
  return out;
}

void Progress::update(std::size_t done, const std::string& detail) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const bool due = std::chrono::duration<double>(now - last_).count() >= interval_s_;
  if (log_.live()) {
    log_.live_line(line(done, detail));
    if (due) log_.to_file(line(done, detail));
  } else if (due) {
    log_.info(line(done, detail));
  }
  if (due) last_ = now;
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  const std::string l = line(done_, "done");
  if (log_.live()) {
    log_.live_line(l);
    log_.end_live_line();
    log_.to_file(l);
  } else if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >= interval_s_) {
    log_.info(l);  // long work ends with its line; short work leaves it to the file
  } else {
    log_.debug(l);
  }
}

}  // namespace interplay::app
