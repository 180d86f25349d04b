// SIGINT and SIGTERM during a render: the first one asks the render to stop after the batch in
// flight (so the samples done are written out); a second one ends the process at once.
#pragma once

namespace swell {

void install_stop_signal_handlers();
// The signal that asked to stop (SIGINT or SIGTERM), or 0.
int stop_signal();

}  // namespace swell
