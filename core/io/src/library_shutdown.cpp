#include "shearcell/io/library_shutdown.h"

#include <hdf5.h>

namespace shearcell::io {

void skip_library_shutdown_at_exit() {
  // Fails harmlessly when the library is already initialised.
  H5dont_atexit();
}

}  // namespace shearcell::io
