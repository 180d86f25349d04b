#include "core/stop_signal.h"

#include <csignal>

namespace swell {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_second_signal_ends = 1;

extern "C" void handle_stop_signal(int sig) {
  if (g_stop_signal != 0 && g_second_signal_ends) {
    // Second signal: give up on the graceful stop.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  if (g_stop_signal == 0) g_stop_signal = sig;
}

}  // namespace

void install_stop_signal_handlers(bool second_signal_ends) {
  g_second_signal_ends = second_signal_ends ? 1 : 0;
  std::signal(SIGINT, handle_stop_signal);
  std::signal(SIGTERM, handle_stop_signal);
}

int stop_signal() {
  return g_stop_signal;
}

}  // namespace swell
