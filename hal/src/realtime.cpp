#include "amr/hal/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace amr::hal {

namespace {

std::string describe_errno(int err) {
  return std::string(err == EPERM    ? "EPERM"
                     : err == EINVAL ? "EINVAL"
                                     : "error") +
         ": " + std::strerror(err);
}

void append(std::string& text, const std::string& line) {
  if (!text.empty()) {
    text += "; ";
  }
  text += line;
}

}  // namespace

RealtimeResult apply_realtime(const RealtimeRequest& request) {
  RealtimeResult result;
  if (request.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      result.memory_locked = true;
    } else {
      append(result.refused, "mlockall refused (" + describe_errno(errno) + "): memory may page");
    }
  }
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (err == 0) {
      result.pinned = true;
    } else {
      append(result.refused, "CPU " + std::to_string(request.cpu) + " affinity refused (" +
                                 describe_errno(err) + ")");
    }
  }
  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (err == 0) {
      result.fifo = true;
    } else {
      append(result.refused, "SCHED_FIFO " + std::to_string(request.fifo_priority) +
                                 " not permitted (" + describe_errno(err) +
                                 "): running SCHED_OTHER");
    }
  }
  return result;
}

void set_thread_name(const std::string& name) {
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

}  // namespace amr::hal
