#pragma once
// SIGTERM and SIGUSR1 (what Slurm sends before a job's time limit) ask the run to write a
// checkpoint at the end of the current step and stop. The handler only records the signal;
// the run loop polls it once a step and agrees on it across ranks.

namespace tidesph::app {

void install_stop_handlers();
// The signal received on this process, 0 if none.
int stop_signal();
// For tests: as if `signal` had arrived.
void request_stop(int signal);

}  // namespace tidesph::app
