// SIGINT and SIGTERM during a render: the first one asks the render to stop after the batch in
// flight (so the samples done are written out); a second one ends the process at once.
#pragma once

namespace swell {

// second_signal_ends: a second signal ends the process at once. Ranks of an MPI job pass false:
// mpirun turns one SIGINT into a SIGTERM to every rank, and it sends SIGKILL itself when a rank
// takes too long, so a rank only ever needs to stop gracefully.
void install_stop_signal_handlers(bool second_signal_ends = true);
// The signal that asked to stop (SIGINT or SIGTERM), or 0.
int stop_signal();

}  // namespace swell
