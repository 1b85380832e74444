#pragma once
// The in-process simulator's agents stepped on several threads within one tick. The caller and
// threads() - 1 workers split [0, n) into contiguous chunks, one per thread, the caller taking
// the first; run() returns when every chunk is done. The work of one index may touch only what
// belongs to that index (an agent, its bus endpoint): results cannot depend on the number of
// threads. An exception thrown for an index is rethrown by run() (the lowest chunk's first).

#include <algorithm>
#include <barrier>
#include <exception>
#include <functional>
#include <thread>
#include <utility>
#include <vector>

namespace bpe::detail {

class TickWorkers {
 public:
  explicit TickWorkers(int threads)
      : threads_(std::max(1, threads)), start_(threads_), done_(threads_), errors_(threads_) {
    for (int t = 1; t < threads_; ++t) {
      pool_.emplace_back([this, t] {
        for (;;) {
          start_.arrive_and_wait();
          if (stop_) return;
          work(t);
          done_.arrive_and_wait();
        }
      });
    }
  }
  TickWorkers(const TickWorkers&) = delete;
  TickWorkers& operator=(const TickWorkers&) = delete;
  ~TickWorkers() {
    stop_ = true;
    if (threads_ > 1) start_.arrive_and_wait();
    for (std::thread& w : pool_) w.join();
  }

  int threads() const { return threads_; }

  /// Calls f(i) for every i in [0, n); returns when all calls are done.
  void run(int n, const std::function<void(int)>& f) {
    if (threads_ == 1) {
      for (int i = 0; i < n; ++i) f(i);
      return;
    }
    n_ = n;
    f_ = &f;
    start_.arrive_and_wait();  // the barrier orders n_ and f_ before the workers read them
    work(0);
    done_.arrive_and_wait();
    f_ = nullptr;
    std::exception_ptr first;
    for (std::exception_ptr& e : errors_) {
      if (e && !first) first = e;
      e = nullptr;
    }
    if (first) std::rethrow_exception(first);
  }

 private:
  void work(int t) {
    const int chunk = (n_ + threads_ - 1) / threads_;
    const int end = std::min(n_, (t + 1) * chunk);
    try {
      for (int i = t * chunk; i < end; ++i) (*f_)(i);
    } catch (...) {
      errors_[t] = std::current_exception();
    }
  }

  const int threads_;
  std::barrier<> start_, done_;
  std::vector<std::exception_ptr> errors_;
  std::vector<std::thread> pool_;
  int n_ = 0;
  const std::function<void(int)>* f_ = nullptr;
  bool stop_ = false;  ///< written before the start barrier, read after it
};

}  // namespace bpe::detail
