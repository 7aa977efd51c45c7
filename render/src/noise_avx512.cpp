// The pixel loop with AVX-512 (noise_vector.inc): AVX2's groups of four, and eight sky pixels at once. Compiled with
// -ffp-contract=off (render/CMakeLists.txt): AVX-512 has fused multiply-adds, which would change the lanes' sums.
#define STARFIX_NOISE_TARGET "avx2,avx512f,avx512dq,avx512vl"
#define STARFIX_NOISE_RUN run_avx512
#define STARFIX_NOISE_HAS has_avx512
#define STARFIX_NOISE_CPU                                                                                       \
  (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && \
   __builtin_cpu_supports("avx512vl"))
#define STARFIX_NOISE_WIDE 1
#include "noise_vector.inc"
