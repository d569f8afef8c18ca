// A CSV logger over a preallocated ring buffer: the real-time side pushes
// rows without blocking (single producer), another thread or the same
// thread between periods drains them to a file (single consumer). Lock-free
// with acquire/release atomics; a row pushed into a full ring is dropped
// and counted, never waited for.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_RING_LOG_H_
#define PNEUMO_RUNTIME_RING_LOG_H_

#include <atomic>
#include <cstdio>

namespace pneumo::rt {

// Rows of 1 + Cols doubles (time first), Capacity rows.
template <int Cols, int Capacity>
class RingLog {
 public:
  static constexpr int kCols = Cols > 0 ? Cols : 1;
  static_assert(Capacity > 1, "the ring needs room for at least two rows");

  // Copies one row in; false (and counted) when the ring is full.
  bool push(double time, const double* values) {
    const long head = head_.load(std::memory_order_relaxed);
    const long tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    double* row = rows_[head % Capacity];
    row[0] = time;
    for (int k = 0; k < Cols; ++k) row[1 + k] = values[k];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Rows waiting to be written.
  long pending() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_relaxed);
  }
  long dropped() const { return dropped_.load(std::memory_order_relaxed); }

  // Writes the header "time,name,..." (consumer side).
  static void writeHeader(std::FILE* out, const char* const* names) {
    std::fputs("time", out);
    for (int k = 0; k < Cols; ++k) std::fprintf(out, ",%s", names[k]);
    std::fputc('\n', out);
  }

  // Writes every pending row as CSV; returns the number written (consumer side).
  long drain(std::FILE* out) {
    long written = 0;
    long tail = tail_.load(std::memory_order_relaxed);
    const long head = head_.load(std::memory_order_acquire);
    for (; tail < head; ++tail, ++written) {
      const double* row = rows_[tail % Capacity];
      std::fprintf(out, "%.17g", row[0]);
      for (int k = 0; k < Cols; ++k) std::fprintf(out, ",%.17g", row[1 + k]);
      std::fputc('\n', out);
      tail_.store(tail + 1, std::memory_order_release);
    }
    return written;
  }

 private:
  double rows_[Capacity][1 + kCols] = {};
  std::atomic<long> head_{0}, tail_{0}, dropped_{0};
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_RING_LOG_H_
