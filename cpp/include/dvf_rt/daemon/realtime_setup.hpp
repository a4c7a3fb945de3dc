// The operating system's real-time set-up of the daemon, each step saying on stderr when it is
// not permitted and the daemon running on without it: memory locked (mlockall), no deep idle
// states while it runs (/dev/cpu_dma_latency held at 0, as cyclictest does: a wake-up from deep
// idle costs tens of microseconds), SCHED_FIFO for the real-time thread, and that thread alone
// on one CPU with the others kept off it.
#pragma once

#include <initializer_list>
#include <thread>

namespace dvf_rt {

// Memory locked and idle states held shallow while it lives.
class RealtimeSession {
 public:
  RealtimeSession();
  ~RealtimeSession();
  RealtimeSession(const RealtimeSession&) = delete;
  RealtimeSession& operator=(const RealtimeSession&) = delete;

 private:
  int dma_latency_fd_ = -1;
};

// The calling thread on SCHED_FIFO at `priority`.
void use_fifo_scheduling(int priority);
// `rt` alone on `cpu`, `others` on the remaining CPUs (a warning when the CPU does not exist;
// the threads then stay where the scheduler puts them).
void pin_threads(int cpu, std::thread& rt, std::initializer_list<std::thread*> others);

}  // namespace dvf_rt
