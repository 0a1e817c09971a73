#include "skelmo/train/interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace skelmo::train {
namespace {

std::atomic<bool> requested{false};

void on_signal(int) {
  // Only async-signal-safe calls here: write and _exit.
  if (requested.exchange(true)) {
    const char* text = "\nskelmo: interrupted again: exiting now\n";
    [[maybe_unused]] auto n = ::write(STDERR_FILENO, text, std::strlen(text));
    ::_exit(130);
  }
  const char* text =
      "\nskelmo: interrupt: saving a checkpoint after this step (Ctrl-C again to quit now)\n";
  [[maybe_unused]] auto n = ::write(STDERR_FILENO, text, std::strlen(text));
}

}  // namespace

void install_interrupt_handler() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool interrupt_requested() {
  return requested.load();
}

void request_interrupt(bool value) {
  requested.store(value);
}

}  // namespace skelmo::train
