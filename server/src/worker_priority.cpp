#include "shearcell/server/worker_priority.h"

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace shearcell::server {

int this_thread_nice() {
  // On Linux PRIO_PROCESS with a thread id addresses that one thread.
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  return errno == 0 ? nice : 0;
}

void deprioritize_this_thread(int increment, const char* name) {
  pthread_setname_np(pthread_self(), name);
  if (increment <= 0) return;
  // Raising one's own nice value needs no privilege; failure leaves the thread as it was.
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()),
              std::min(19, this_thread_nice() + increment));
}

}  // namespace shearcell::server
