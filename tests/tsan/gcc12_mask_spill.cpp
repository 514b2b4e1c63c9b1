// SPDX-License-Identifier: Apache-2.0
//
// tests/tsan/gcc12_mask_spill.cpp — standalone reproducer of the g++ 12.2 wrong code behind
// the avx512 finding of tests/tsan/README.md; not part of the build. A 16-lane compare mask
// zero-extended to 32 bits (what movemask() in simd/avx512/vmask16.h does) is combined into
// *avx512f_cmpv16si3_zero_extendsi_2, whose split writes only the low 16 bits of the 32-bit
// pseudo. When that pseudo is spilled (calls clobber every k register; here the sanitizer
// calls and a few live values leave no GPR for it) the spill is `kmovw %k0, N(%rsp)`, 2
// bytes, and the reads are `movl N(%rsp)`, 4 bytes: bits 16..31 are whatever the stack held.
//   g++ -O2 -fno-omit-frame-pointer -fsanitize=thread FLAGS tests/tsan/gcc12_mask_spill.cpp
//       -o /tmp/mask_spill && /tmp/mask_spill
// with FLAGS the avx512 flags of simd/isa.cmake (-mavx2 -mfma -mbmi -mbmi2 -mlzcnt -mf16c
// -mavx512f -mavx512vl -mavx512bw -mavx512dq -mavx512cd; -mavx512bw is what enables the pattern)
// prints "bits = 0xffff0000 (WRONG ...)" with g++ 12.2.0 (Debian 12.2.0-14+deb12u1); so
// does -fsanitize=address,undefined; without a sanitizer the value stays in a register here.
#include <immintrin.h>

#include <cstdint>
#include <cstdio>

__attribute__((noinline)) int use(int a) {
    asm volatile("" : "+r"(a));
    return a;
}

__attribute__((noinline)) unsigned f(const int* p, const int* q) {
    alignas(64) int buf[16];
    _mm512_store_si512(buf, _mm512_set1_epi32(-1));
    use(buf[3]);
    const __m512i v = _mm512_loadu_si512(p);
    const __mmask16 m = _mm512_cmpneq_epi32_mask(v, _mm512_set1_epi32(-1));
    const uint32_t bits = m;  // zero-extension: bits 16..31 are 0
    int a = q[0], b = q[1], c = q[2], d = q[3], e = q[4], g = q[5], h = q[6];
    a = use(a + b); b = use(b + c); c = use(c + d); d = use(d + e); e = use(e + g); g = use(g + h);
    h = use(h + a);
    const __m512i w = _mm512_mask_blend_epi32(m, _mm512_set1_epi32(7), v);  // m itself still live
    return bits + unsigned(use(_mm512_reduce_add_epi32(w)) + a + b + c + d + e + g + h) * 0u;
}

// What an earlier call leaves below main's frame: all ones, like the shading kernel's
// instBuf of background ids (-1) did in the slot the mask was later spilled to.
__attribute__((noinline)) int dirtyStack() {
    volatile int junk[1024];
    for (int i = 0; i < 1024; ++i) junk[i] = -1;
    return junk[7];
}

int main() {
    int ids[16], q[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    for (int& i : ids) i = -1;  // no lane covered: bits must be 0
    dirtyStack();
    const unsigned bits = f(ids, q);
    std::printf("bits = %#x (%s)\n", bits, bits == 0 ? "ok" : "WRONG: bits 16..31 from the stack");
    return bits != 0;
}
