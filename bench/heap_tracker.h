#pragma once
// Peak heap use of a block of code, measured by replacing the global operator new/delete in the
// benchmark executable (heap_tracker.cpp). Counts everything allocated through operator new
// (std::vector, std::string, ...) by any thread; Eigen's dynamic matrices go through malloc and
// are NOT counted. Used for the "peak extra memory" counters: run the code once inside a
// HeapPeakScope, outside the timing loop.

#include <cstdint>

namespace evbatch::bench {

// Bytes currently allocated through operator new (live), process-wide.
[[nodiscard]] std::int64_t live_heap_bytes();

// While alive, tracks the largest live_heap_bytes() seen; peak_extra_bytes() is that peak
// minus the live bytes when the scope began. Scopes do not nest.
class HeapPeakScope {
 public:
  HeapPeakScope();
  ~HeapPeakScope();
  HeapPeakScope(const HeapPeakScope&) = delete;
  HeapPeakScope& operator=(const HeapPeakScope&) = delete;
  [[nodiscard]] std::int64_t peak_extra_bytes() const;

 private:
  std::int64_t baseline_ = 0;
};

}  // namespace evbatch::bench
