#pragma once
// STARFIX_ROW_LOOP marks a per-pixel row loop that is compiled twice on x86-64, for AVX2 and for the baseline
// (SSE2), the loader choosing one by the CPU (GCC's target_clones, an ifunc): twice the lanes where the CPU has them.
// The same operations either way: AVX2 alone has no fused multiply-add to contract a multiply and an add into, so
// the results are the baseline's bit for bit. Elsewhere (another architecture or compiler) it is nothing.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define STARFIX_ROW_LOOP [[gnu::target_clones("avx2", "default")]]
#else
#define STARFIX_ROW_LOOP
#endif
