#include "interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace vxp {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_depth{0};
struct sigaction g_previous_int {
}, g_previous_term{};

extern "C" void on_signal(int signal_number) {
  // Only async-signal-safe work here: a lock-free atomic store.
  int expected = 0;
  g_signal.compare_exchange_strong(expected, signal_number);
}

}  // namespace

InterruptScope::InterruptScope() {
  if (g_depth.fetch_add(1) > 0) return;
  g_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking read returns EINTR and the caller polls the flag
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptScope::~InterruptScope() {
  if (g_depth.fetch_sub(1) > 1) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

void request_interrupt(int signal_number) { on_signal(signal_number); }

void throw_if_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}

void run_interruptible(const std::function<void()>& work) {
  int signal_number = 0;
  {
    InterruptScope scope;
    try {
      work();
      return;
    } catch (const Interrupted&) {
      signal_number = interrupt_signal();
    }
  }
  std::fprintf(stderr, "\nvxp: interrupted\n");
  std::fflush(stderr);
  if (signal_number == 0) signal_number = SIGINT;
  signal(signal_number, SIG_DFL);
  raise(signal_number);
  _exit(128 + signal_number);  // not reached: the default action of SIGINT and SIGTERM ends the process
}

}  // namespace vxp
