// HDF5's own exit handler loops and crashes when a file could not be closed (a write
// on a full disk fails inside H5Fcreate and the library keeps the file in its list). A
// long-running process that survives a full disk calls this first, before any HDF5 call,
// so that its exit stays clean; files are closed by their owners as before.
#pragma once

namespace shearcell::io {

void skip_library_shutdown_at_exit();

}  // namespace shearcell::io
