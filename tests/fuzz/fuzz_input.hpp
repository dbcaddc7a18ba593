#pragma once
// What the fuzz targets share: an invariant check, and a fuzzer's input cut
// into the chunks a serial port would deliver.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>

namespace we::fuzz {

/// A broken invariant: said on stderr, then abort() (what libFuzzer records).
inline void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "invariant broken: %s\n", what);
  std::abort();
}

/// The first byte seeds the chunk sizes (1 to 64 bytes), the rest is the stream.
inline void feed_in_chunks(const std::uint8_t* data, std::size_t size,
                           const std::function<void(const std::uint8_t*, std::size_t)>& feed) {
  if (size == 0) return;
  std::uint32_t state = data[0] * 2654435761u + 1u;  // a small LCG: deterministic per input
  std::size_t at = 1;
  while (at < size) {
    state = state * 1664525u + 1013904223u;
    const std::size_t n = std::min<std::size_t>(1 + (state >> 24) % 64, size - at);
    feed(data + at, n);
    at += n;
  }
}

}  // namespace we::fuzz
