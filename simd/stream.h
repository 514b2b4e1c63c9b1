// SPDX-License-Identifier: Apache-2.0
//
// stream.h — non-temporal ("streaming") fills for the frame-sized arrays, used where a
// bin's pixels are written once and not read back by this thread: the background of a bin
// that no triangle touches. A streamed store writes the line without first reading it
// (no read-for-ownership) and does not evict the bins' working set. Measured on the
// development machine (Sapphire Rapids, one thread, 1080p, 36 B a pixel written bin row by
// bin row): std::fill_n 5.7 ms, 64-byte ordinary stores 4.9 ms, 16- or 64-byte streamed
// stores 3.2 ms. 16-byte SSE2 stores are as fast as 64-byte ones (the write-combining
// buffers merge them), so this is baseline x86-64 code, compiled once in tessera_cpu and
// not per ISA: one definition, no ODR trap between TUs built with different -m flags.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tessera::simd {

/// p[0..n) = value. The 16-byte aligned middle is streamed, the ends stored normally.
void streamFill(float* p, size_t n, float value);
void streamFill(uint32_t* p, size_t n, uint32_t value);
void streamFill(double* p, size_t n, double value);
/// Orders this thread's streamed stores before its later stores (`_mm_sfence`): streamed
/// stores are weakly ordered, so a writer calls this once when its bin is done, before the
/// hand-off (a task's end) that makes the bin visible to other threads.
void streamFence();

}  // namespace tessera::simd
