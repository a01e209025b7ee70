#include "heap_tracker.h"

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace evbatch::bench {
namespace {

std::atomic<std::int64_t> g_live{0};
std::atomic<std::int64_t> g_peak{0};
std::atomic<bool> g_tracking_peak{false};

// malloc_usable_size gives the size at free time without a header of our own; it may exceed
// the requested size by a few bytes, consistently for allocation and release.
void note_allocated(void* p) {
  const auto bytes = static_cast<std::int64_t>(malloc_usable_size(p));
  const std::int64_t now = g_live.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  if (g_tracking_peak.load(std::memory_order_relaxed)) {
    std::int64_t peak = g_peak.load(std::memory_order_relaxed);
    while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
  }
}

void note_released(void* p) {
  if (p == nullptr) return;
  g_live.fetch_sub(static_cast<std::int64_t>(malloc_usable_size(p)), std::memory_order_relaxed);
}

void* allocate(std::size_t size) {
  void* p = std::malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  note_allocated(p);
  return p;
}

void* allocate_aligned(std::size_t size, std::size_t alignment) {
  void* p = nullptr;
  if (alignment < sizeof(void*)) alignment = sizeof(void*);
  if (posix_memalign(&p, alignment, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  note_allocated(p);
  return p;
}

void release(void* p) {
  note_released(p);
  std::free(p);
}

}  // namespace

std::int64_t live_heap_bytes() { return g_live.load(std::memory_order_relaxed); }

HeapPeakScope::HeapPeakScope() : baseline_(live_heap_bytes()) {
  g_peak.store(baseline_, std::memory_order_relaxed);
  g_tracking_peak.store(true, std::memory_order_relaxed);
}

HeapPeakScope::~HeapPeakScope() { g_tracking_peak.store(false, std::memory_order_relaxed); }

std::int64_t HeapPeakScope::peak_extra_bytes() const {
  return g_peak.load(std::memory_order_relaxed) - baseline_;
}

}  // namespace evbatch::bench

// Global replacements ([replacement.functions]); every form routes through the counters.
void* operator new(std::size_t size) { return evbatch::bench::allocate(size); }
void* operator new[](std::size_t size) { return evbatch::bench::allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return evbatch::bench::allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return evbatch::bench::allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t al) {
  return evbatch::bench::allocate_aligned(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return evbatch::bench::allocate_aligned(size, static_cast<std::size_t>(al));
}
void operator delete(void* p) noexcept { evbatch::bench::release(p); }
void operator delete[](void* p) noexcept { evbatch::bench::release(p); }
void operator delete(void* p, std::size_t) noexcept { evbatch::bench::release(p); }
void operator delete[](void* p, std::size_t) noexcept { evbatch::bench::release(p); }
void operator delete(void* p, std::align_val_t) noexcept { evbatch::bench::release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { evbatch::bench::release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  evbatch::bench::release(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  evbatch::bench::release(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { evbatch::bench::release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { evbatch::bench::release(p); }
