#include "dvf_rt/daemon/realtime_setup.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace dvf_rt {

RealtimeSession::RealtimeSession() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "dvf-rtd: warning: mlockall failed (%s); memory may page\n",
                 std::strerror(errno));
  }
  dma_latency_fd_ = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  const int32_t zero = 0;
  if (dma_latency_fd_ < 0 ||
      write(dma_latency_fd_, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
    std::fprintf(stderr, "dvf-rtd: note: /dev/cpu_dma_latency not set (%s); idle states stay\n",
                 std::strerror(errno));
  }
}

RealtimeSession::~RealtimeSession() {
  if (dma_latency_fd_ >= 0) close(dma_latency_fd_);  // the request holds while it is open
}

void use_fifo_scheduling(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (err != 0) {
    std::fprintf(stderr,
                 "dvf-rtd: warning: no SCHED_FIFO (%s); running without real-time priority\n",
                 std::strerror(err));
  }
}

void pin_threads(int cpu, std::thread& rt, std::initializer_list<std::thread*> others) {
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  cpu_set_t one, rest;
  CPU_ZERO(&one);
  CPU_ZERO(&rest);
  CPU_SET(cpu, &one);
  for (int c = 0; c < n; ++c)
    if (c != cpu) CPU_SET(c, &rest);
  const int err = pthread_setaffinity_np(rt.native_handle(), sizeof one, &one);
  if (err != 0) {
    std::fprintf(stderr, "dvf-rtd: warning: realtime.cpu = %d not usable (%s; %d CPUs)\n", cpu,
                 std::strerror(err), n);
    return;
  }
  if (CPU_COUNT(&rest) == 0) return;
  for (std::thread* t : others) pthread_setaffinity_np(t->native_handle(), sizeof rest, &rest);
}

}  // namespace dvf_rt
