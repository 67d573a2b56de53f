#pragma once
// Ctrl-C and kill: SIGINT and SIGTERM ask a long run to stop at its next tick, so that it
// writes what it has finished and a report saying it was interrupted. A second signal ends
// the process at once (the files written so far are complete: every write is atomic).

#include <string_view>

namespace rescue {

// Installs the handlers (once; later calls do nothing).
void install_interrupt_handlers();
// True once SIGINT or SIGTERM arrived (cheap: one relaxed atomic load).
bool interrupt_requested();
// The signal's number and name ("SIGINT", "SIGTERM"), 0 and "" while none arrived.
int interrupt_signal();
std::string_view interrupt_signal_name();
// For tests: behave as if `signal` arrived (0 clears it).
void simulate_interrupt(int signal);

// Peak resident memory of this process so far (bytes; getrusage's ru_maxrss).
long long peak_resident_bytes();

}  // namespace rescue
