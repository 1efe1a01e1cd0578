// Ctrl-C for long work. While an InterruptScope lives, SIGINT and SIGTERM only raise a flag; every stage
// polls it between units of work (a tile, a level, a section) through throw_if_interrupted(), and the
// exception unwinds the stage: destructors remove the temporary files (PackageWriter, write_atomically), so
// nothing half-written is left under any name. run_interruptible() then ends the process by the signal
// itself, the way a shell expects an interrupted program to end (its status reads 130 after Ctrl-C, 143
// after SIGTERM), so that a script looping over conversions stops too.
//
// Cost: one relaxed atomic load per poll.
#pragma once

#include <exception>
#include <functional>

namespace vxp {

// Thrown by throw_if_interrupted(); not a vxp::Error, so no stage reports it as a failure of its input.
class Interrupted : public std::exception {
 public:
  const char* what() const noexcept override { return "interrupted"; }
};

// Installs the handlers for SIGINT and SIGTERM on construction and restores the previous ones on destruction.
// Scopes may nest; the flag is cleared when the outermost one is made.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

// The signal received since the outermost InterruptScope began (SIGINT, SIGTERM), or 0.
int interrupt_signal();
inline bool interrupt_requested() { return interrupt_signal() != 0; }
// Raises the flag as SIGINT would (for tests and for a parent that stops its workers).
void request_interrupt(int signal_number);
// Throws Interrupted if a signal arrived.
void throw_if_interrupted();

// Runs `work` inside an InterruptScope. If it throws Interrupted, prints "vxp: interrupted" on stderr and ends
// the process with the signal that interrupted it (default action). Other exceptions pass through.
void run_interruptible(const std::function<void()>& work);

}  // namespace vxp
