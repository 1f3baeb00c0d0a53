// Simulation threads run below the HTTP threads: when every core simulates, a status request
// must still be scheduled at once (service.md: GET /v1/jobs/{id} p99 within 5 ms with every
// worker busy). Linux keeps the nice value per thread and new threads inherit it, so the
// engine threads a job starts run at the worker's level too.
#pragma once

namespace shearcell::server {

/// Raises the calling thread's nice value by `increment` (capped at 19; 0 leaves it alone)
/// and names it `name` (at most 15 characters, shown by top -H and ps -L).
void deprioritize_this_thread(int increment, const char* name);

/// The calling thread's nice value.
int this_thread_nice();

}  // namespace shearcell::server
