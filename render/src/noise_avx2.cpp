// The pixel loop four pixels at a time in AVX2 (noise_vector.inc).
#define STARFIX_NOISE_TARGET "avx2"
#define STARFIX_NOISE_RUN run_avx2
#define STARFIX_NOISE_HAS has_avx2
#define STARFIX_NOISE_CPU __builtin_cpu_supports("avx2")
#define STARFIX_NOISE_WIDE 0
#include "noise_vector.inc"
