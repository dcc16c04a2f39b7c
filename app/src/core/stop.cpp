#include "core/stop.hpp"

#include <csignal>

namespace interplay::app {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int sig) {
  g_stop_signal.store(sig);
  g_stop.store(true);
}

}  // namespace

const std::atomic<bool>* stop_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  return &g_stop;
}

bool stop_requested() { return g_stop.load(); }

int stop_exit_status() { return g_stop.load() ? 128 + g_stop_signal.load() : 0; }

}  // namespace interplay::app
