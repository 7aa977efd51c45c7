// The pixel loop with every effect on, four pixels at a time in AVX2 (chosen at run time; the scalar loop where the
// CPU lacks it). Each lane computes what PixelLoop::pixel<true> computes, with the same operations in the same order
// (no fused multiply-add: the target is AVX2 alone, and the AVX-512 build is compiled with -ffp-contract=off), so the
// frame is the scalar loop's bit for bit. A lane the vector path does not finish is redone by pixel<true>: a hot
// pixel, a ziggurat rejection (~1.2 % of each normal), a table draw past its guide's second entry, a fraction above
// its table that draws 4 or more. A group of four sky pixels (most of a frame) takes one word and one table read a
// lane (sky_quantile.hpp) and nothing else; with AVX-512, eight sky pixels at once.
//
// Included by noise_avx2.cpp and noise_avx512.cpp, which define
//   STARFIX_NOISE_TARGET  the functions' target attribute ("avx2", or AVX-512 added),
//   STARFIX_NOISE_RUN     the loop's name (run_avx2, run_avx512), STARFIX_NOISE_HAS its CPU test,
//   STARFIX_NOISE_WIDE    1 for the eight-lane sky block.
#include "noise_loop.hpp"
#include "sky_quantile.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#include <algorithm>
#include <cstring>

namespace starfix::render {

namespace {

#define STARFIX_VECTOR [[gnu::target(STARFIX_NOISE_TARGET)]] inline

// A gather with every lane on (the plain intrinsic starts from an undefined register, which GCC 12 warns of).
STARFIX_VECTOR __m256d gather(const double* base, __m128i index) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, all, 8);
}

// The low 64 bits of a * c, four lanes (AVX2 multiplies 32 x 32 -> 64 bits only).
STARFIX_VECTOR __m256i mul64(__m256i a, std::uint64_t c) {
  const __m256i lo = _mm256_set1_epi64x(static_cast<long long>(c & 0xffffffffULL));
  const __m256i hi = _mm256_set1_epi64x(static_cast<long long>(c >> 32));
  const __m256i cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), lo), _mm256_mul_epu32(a, hi));
  return _mm256_add_epi64(_mm256_mul_epu32(a, lo), _mm256_slli_epi64(cross, 32));
}

STARFIX_VECTOR __m256i splitmix64_mix(__m256i z) {  // random.hpp's, four lanes
  z = mul64(_mm256_xor_si256(z, _mm256_srli_epi64(z, 30)), 0xbf58476d1ce4e5b9ULL);
  z = mul64(_mm256_xor_si256(z, _mm256_srli_epi64(z, 27)), 0x94d049bb133111ebULL);
  return _mm256_xor_si256(z, _mm256_srli_epi64(z, 31));
}

STARFIX_VECTOR __m256d uniform52(__m256i w) {
  const __m256i bits = _mm256_or_si256(_mm256_srli_epi64(w, 12), _mm256_set1_epi64x(0x3ff0000000000000LL));
  return _mm256_sub_pd(_mm256_castsi256_pd(bits), _mm256_set1_pd(1.0));
}

// The 32-bit halves of four 64-bit lanes: the low ones in the first result, the high ones in the second.
STARFIX_VECTOR void halves(__m256i w, __m128i& lo, __m128i& hi) {
  const __m256i p = _mm256_permutevar8x32_epi32(w, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
  lo = _mm256_castsi256_si128(p);
  hi = _mm256_extracti128_si256(p, 1);
}

// A ziggurat layer's width and acceptance bound side by side: one 16-byte load a lane instead of two gathers.
struct alignas(16) Layer {
  double w;
  std::uint32_t k, pad;
};

// The ziggurat's first attempt on each lane's word: x = hz w[iz], accepted where |hz| < k[iz] (unsigned).
STARFIX_VECTOR __m256d ziggurat(__m256i w, const Layer* layers, __m256d& accepted) {
  __m128i hz, high;
  halves(w, hz, high);
  const __m128i iz = _mm_and_si128(high, _mm_set1_epi32(127));
  const __m128i e0 = _mm_load_si128(reinterpret_cast<const __m128i*>(layers + _mm_extract_epi32(iz, 0)));
  const __m128i e1 = _mm_load_si128(reinterpret_cast<const __m128i*>(layers + _mm_extract_epi32(iz, 1)));
  const __m128i e2 = _mm_load_si128(reinterpret_cast<const __m128i*>(layers + _mm_extract_epi32(iz, 2)));
  const __m128i e3 = _mm_load_si128(reinterpret_cast<const __m128i*>(layers + _mm_extract_epi32(iz, 3)));
  const __m256d width = _mm256_castsi256_pd(
      _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_unpacklo_epi64(e0, e1)), _mm_unpacklo_epi64(e2, e3), 1));
  const __m128i k =
      _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(_mm_unpackhi_epi64(e0, e1)),
                                      _mm_castsi128_ps(_mm_unpackhi_epi64(e2, e3)), _MM_SHUFFLE(2, 0, 2, 0)));
  const __m128i sign = _mm_set1_epi32(static_cast<int>(0x80000000U));
  const __m128i ok = _mm_cmpgt_epi32(_mm_xor_si128(k, sign), _mm_xor_si128(_mm_abs_epi32(hz), sign));
  accepted = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(ok));
  return _mm256_mul_pd(_mm256_cvtepi32_pd(hz), width);
}

// random.hpp's, the same operations; the step index clamped to the table, for the lanes whose x is not a fraction
// (their result is not used).
STARFIX_VECTOR __m256d exp_neg_unit(__m256d x) {
  const __m128i i = _mm_min_epi32(
      _mm_max_epi32(_mm256_cvttpd_epi32(_mm256_mul_pd(x, _mm256_set1_pd(detail::kExpSteps))), _mm_setzero_si128()),
      _mm_set1_epi32(detail::kExpSteps));
  const __m256d b = _mm256_sub_pd(x, _mm256_mul_pd(_mm256_cvtepi32_pd(i), _mm256_set1_pd(1.0 / detail::kExpSteps)));
  const __m256d t = _mm256_xor_pd(b, _mm256_set1_pd(-0.0));
  __m256d p = _mm256_set1_pd(detail::kExpNegSeries[6]);
  for (int n = 5; n >= 0; --n)
    p = _mm256_add_pd(_mm256_mul_pd(p, t), _mm256_set1_pd(detail::kExpNegSeries[static_cast<std::size_t>(n)]));
  return _mm256_mul_pd(gather(detail::kExpNegStep.data(), i), p);
}

// std::clamp(v, lo, hi): lo where v < lo, else hi where hi < v, else v.
STARFIX_VECTOR __m256d clamp(__m256d v, __m256d lo, __m256d hi) {
  v = _mm256_blendv_pd(v, lo, _mm256_cmp_pd(v, lo, _CMP_LT_OQ));
  return _mm256_blendv_pd(v, hi, _mm256_cmp_pd(hi, v, _CMP_LT_OQ));
}

// sky_quantile.hpp's sky_quantile, four lanes: the same operations (the cell from w's exponent and next bits, the
// cubic across it), the cells' four coefficients one 32-byte load a lane.
STARFIX_VECTOR __m256d sky_quantile(__m256i word, const double* cells) {
  const __m256i w_bits = _mm256_or_si256(_mm256_srli_epi64(word, 12), _mm256_set1_epi64x(0x3fe0000000000000LL));
  const __m256i bits = _mm256_castpd_si256(_mm256_sub_pd(_mm256_castsi256_pd(w_bits), _mm256_set1_pd(0.5)));
  const __m256i octave = _mm256_sub_epi64(_mm256_set1_epi64x(1021), _mm256_srli_epi64(bits, 52));
  const __m256i inside = _mm256_cmpgt_epi64(_mm256_set1_epi64x(detail::kSkyOctaves), octave);
  const __m256i sub = _mm256_and_si256(_mm256_srli_epi64(bits, 52 - detail::kSkyCellBits),
                                       _mm256_set1_epi64x(detail::kSkyCellsPerOctave - 1));
  __m256i cell = _mm256_blendv_epi8(
      _mm256_set1_epi64x(static_cast<long long>(detail::kSkyCellsPerHalf - detail::kSkyCellsPerOctave)),
      _mm256_add_epi64(_mm256_slli_epi64(octave, detail::kSkyCellBits), sub), inside);
  const __m256i t_bits = _mm256_or_si256(
      _mm256_and_si256(_mm256_slli_epi64(bits, detail::kSkyCellBits), _mm256_set1_epi64x(0x000fffffffffffffLL)),
      _mm256_set1_epi64x(0x3ff0000000000000LL));
  const __m256d t =
      _mm256_and_pd(_mm256_sub_pd(_mm256_castsi256_pd(t_bits), _mm256_set1_pd(1.0)), _mm256_castsi256_pd(inside));
  // The upper half's cells follow the lower half's (kSkyCellsPerHalf of them, a multiple of the octave's).
  const __m256i side = _mm256_and_si256(word, _mm256_set1_epi64x(1));
  cell = _mm256_add_epi64(cell,
                          _mm256_mul_epu32(side, _mm256_set1_epi64x(static_cast<long long>(detail::kSkyCellsPerHalf))));
  __m128i lo, hi;
  halves(_mm256_slli_epi64(cell, 2), lo, hi);
  const __m256d r0 = _mm256_load_pd(cells + _mm_extract_epi32(lo, 0));
  const __m256d r1 = _mm256_load_pd(cells + _mm_extract_epi32(lo, 1));
  const __m256d r2 = _mm256_load_pd(cells + _mm_extract_epi32(lo, 2));
  const __m256d r3 = _mm256_load_pd(cells + _mm_extract_epi32(lo, 3));
  const __m256d lo01 = _mm256_unpacklo_pd(r0, r1), lo23 = _mm256_unpacklo_pd(r2, r3);
  const __m256d hi01 = _mm256_unpackhi_pd(r0, r1), hi23 = _mm256_unpackhi_pd(r2, r3);
  const __m256d c0 = _mm256_permute2f128_pd(lo01, lo23, 0x20), c2 = _mm256_permute2f128_pd(lo01, lo23, 0x31);
  const __m256d c1 = _mm256_permute2f128_pd(hi01, hi23, 0x20), c3 = _mm256_permute2f128_pd(hi01, hi23, 0x31);
  return _mm256_add_pd(c0,
                       _mm256_mul_pd(t, _mm256_add_pd(c1, _mm256_mul_pd(t, _mm256_add_pd(c2, _mm256_mul_pd(t, c3))))));
}

#if STARFIX_NOISE_WIDE
STARFIX_VECTOR __m512i splitmix64_mix8(__m512i z) {  // random.hpp's, eight lanes (AVX-512 multiplies 64-bit lanes)
  z = _mm512_mullo_epi64(_mm512_xor_si512(z, _mm512_srli_epi64(z, 30)),
                         _mm512_set1_epi64(static_cast<long long>(0xbf58476d1ce4e5b9ULL)));
  z = _mm512_mullo_epi64(_mm512_xor_si512(z, _mm512_srli_epi64(z, 27)),
                         _mm512_set1_epi64(static_cast<long long>(0x94d049bb133111ebULL)));
  return _mm512_xor_si512(z, _mm512_srli_epi64(z, 31));
}

// sky_quantile above, eight lanes: the same operations, the cells' coefficients by four gathers.
STARFIX_VECTOR __m512d sky_quantile8(__m512i word, const double* cells) {
  const __m512i w_bits = _mm512_or_si512(_mm512_srli_epi64(word, 12), _mm512_set1_epi64(0x3fe0000000000000LL));
  const __m512i bits = _mm512_castpd_si512(_mm512_sub_pd(_mm512_castsi512_pd(w_bits), _mm512_set1_pd(0.5)));
  const __m512i octave = _mm512_sub_epi64(_mm512_set1_epi64(1021), _mm512_srli_epi64(bits, 52));
  const __mmask8 inside = _mm512_cmpgt_epi64_mask(_mm512_set1_epi64(detail::kSkyOctaves), octave);
  const __m512i sub = _mm512_and_si512(_mm512_srli_epi64(bits, 52 - detail::kSkyCellBits),
                                       _mm512_set1_epi64(detail::kSkyCellsPerOctave - 1));
  __m512i cell = _mm512_mask_blend_epi64(
      inside, _mm512_set1_epi64(static_cast<long long>(detail::kSkyCellsPerHalf - detail::kSkyCellsPerOctave)),
      _mm512_add_epi64(_mm512_slli_epi64(octave, detail::kSkyCellBits), sub));
  const __m512i t_bits = _mm512_or_si512(
      _mm512_and_si512(_mm512_slli_epi64(bits, detail::kSkyCellBits), _mm512_set1_epi64(0x000fffffffffffffLL)),
      _mm512_set1_epi64(0x3ff0000000000000LL));
  const __m512d t = _mm512_maskz_sub_pd(inside, _mm512_castsi512_pd(t_bits), _mm512_set1_pd(1.0));  // 0 outside
  const __m512i side = _mm512_and_si512(word, _mm512_set1_epi64(1));
  cell = _mm512_add_epi64(
      cell, _mm512_mullo_epi64(side, _mm512_set1_epi64(static_cast<long long>(detail::kSkyCellsPerHalf))));
  const __m512i at = _mm512_slli_epi64(cell, 2);
  const __m512d c0 = _mm512_i64gather_pd(at, cells, 8);
  const __m512d c1 = _mm512_i64gather_pd(_mm512_add_epi64(at, _mm512_set1_epi64(1)), cells, 8);
  const __m512d c2 = _mm512_i64gather_pd(_mm512_add_epi64(at, _mm512_set1_epi64(2)), cells, 8);
  const __m512d c3 = _mm512_i64gather_pd(_mm512_add_epi64(at, _mm512_set1_epi64(3)), cells, 8);
  return _mm512_add_pd(c0,
                       _mm512_mul_pd(t, _mm512_add_pd(c1, _mm512_mul_pd(t, _mm512_add_pd(c2, _mm512_mul_pd(t, c3))))));
}

// Eight sky pixels from k (nothing lit, none hot): the groups' sky branch, lane for lane, and the codes stored.
STARFIX_VECTOR void sky8(std::size_t k, std::uint64_t key, const float* dsnu_e, const double* cells, double K,
                         double offset_dn, double max_dn, std::uint16_t* dn) {
  __m512i counter = _mm512_setr_epi64(1, 4, 7, 10, 13, 16, 19, 22);  // word 3 (k + l) of pixel k + l, l < 8
  counter = _mm512_mullo_epi64(counter, _mm512_set1_epi64(static_cast<long long>(detail::kSplitmixGamma)));
  const __m512i base = _mm512_set1_epi64(static_cast<long long>(key + 3 * k * detail::kSplitmixGamma));
  const __m512i w0 = splitmix64_mix8(_mm512_add_epi64(base, counter));
  const __m512d dsnu = _mm512_cvtps_pd(_mm256_loadu_ps(dsnu_e + k));
  __m512d v = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(K), dsnu), _mm512_set1_pd(offset_dn)),
                            sky_quantile8(w0, cells));
  const __m512d zero = _mm512_setzero_pd(), top = _mm512_set1_pd(max_dn);
  v = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(v, zero, _CMP_LT_OQ), v, zero);  // clamp() above
  v = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(top, v, _CMP_LT_OQ), v, top);
  const __m256i codes = _mm512_cvttpd_epi32(_mm512_add_pd(v, _mm512_set1_pd(0.5)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(dn + k),
                   _mm_packus_epi32(_mm256_castsi256_si128(codes), _mm256_extracti128_si256(codes, 1)));
}
#endif

}  // namespace

bool SensorNoise::PixelLoop::STARFIX_NOISE_HAS() {
  return STARFIX_NOISE_CPU;
}

[[gnu::target(STARFIX_NOISE_TARGET)]] void SensorNoise::PixelLoop::STARFIX_NOISE_RUN(std::size_t k0, std::size_t k1,
                                                                                     std::uint64_t key,
                                                                                     const HotPixel* next_hot) const {
  const NoiseOptions all_on;
  Layer layers[128];
  for (int i = 0; i < 128; ++i) layers[i] = {normal->w_table()[i], normal->k_table()[i], 0};
  const __m256d dark = _mm256_set1_pd(dark_mean_e), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d one_normal_min = _mm256_set1_pd(detail::kOneNormalPoissonMin), too_large = _mm256_set1_pd(1e9);
  const __m256d full_well = _mm256_set1_pd(full_well_e), gain = _mm256_set1_pd(K), offset = _mm256_set1_pd(offset_dn);
  const __m256d read = _mm256_set1_pd(read_dn), top = _mm256_set1_pd(max_dn), half = _mm256_set1_pd(0.5);
  const __m256d read_var = _mm256_set1_pd(read_var_e), merged_max = _mm256_set1_pd(merged_max_e);
  const __m128i last_table = _mm_set1_epi32(static_cast<int>(n_tables - 1));
  // The words of pixel k + l: counter 3 (k + l) + i, i.e. key + (3 (k + l) + i + 1) gamma.
  __m256i lane_counter[3];
  for (int i = 0; i < 3; ++i)
    lane_counter[i] = _mm256_setr_epi64x(static_cast<long long>((0 + i + 1) * detail::kSplitmixGamma),
                                         static_cast<long long>((3 + i + 1) * detail::kSplitmixGamma),
                                         static_cast<long long>((6 + i + 1) * detail::kSplitmixGamma),
                                         static_cast<long long>((9 + i + 1) * detail::kSplitmixGamma));

  std::size_t k = k0;
  for (; k + 4 <= k1; k += 4) {
#if STARFIX_NOISE_WIDE
    if (sky_cells && !cosmic_e && k + 8 <= k1) {
      // Eight sky pixels at once where nothing is lit and none is hot (as the sky groups' test, in floats: exact).
      std::uint64_t hot8;
      std::memcpy(&hot8, is_hot + k, sizeof hot8);
      const __m256 s8 = _mm256_loadu_ps(signal_e + k);
      if (hot8 == 0 && _mm256_movemask_ps(_mm256_cmp_ps(s8, _mm256_setzero_ps(), _CMP_GT_OQ)) == 0) {
        sky8(k, key, dsnu_e, sky_cells, K, offset_dn, max_dn, dn);
        k += 4;  // and 4 more by the loop
        continue;
      }
    }
#endif
    const __m256i base = _mm256_set1_epi64x(static_cast<long long>(key + 3 * k * detail::kSplitmixGamma));

    __m128 signal4 = _mm_loadu_ps(signal_e + k);
    if (cosmic_e) signal4 = _mm_add_ps(signal4, _mm_loadu_ps(cosmic_e + k));
    __m256d signal = _mm256_cvtps_pd(signal4);
    const __m256d lit = _mm256_cmp_pd(signal, zero, _CMP_GT_OQ);
    const unsigned lit_lanes = static_cast<unsigned>(_mm256_movemask_pd(lit));
    // The DSNU (e-): added after the charge's clamp, or to the sky's and the bright lanes' deviates.
    const __m256d dsnu = _mm256_cvtps_pd(_mm_loadu_ps(dsnu_e + k));
    std::uint32_t hot4;
    std::memcpy(&hot4, is_hot + k, sizeof hot4);
    unsigned lanes = 0;  // lanes redone whole by pixel<true>: hot pixels, the rare long steps below
    if (hot4 != 0)
      for (int l = 0; l < 4; ++l) lanes |= ((hot4 >> (8 * l)) & 0xffU) != 0 ? 1U << l : 0U;

    __m256d v;  // the value before its clamp and rounding
    unsigned read_rejected = 0;
    __m256d e = zero;
    __m256i w2 = _mm256_setzero_si256();
    if (sky_cells && lit_lanes == 0) {
      // The sky (most groups of a frame, every group of a dark frame): one deviate a lane from the sky table.
      const __m256i w0 = splitmix64_mix(_mm256_add_epi64(base, lane_counter[0]));
      v = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(gain, dsnu), offset), sky_quantile(w0, sky_cells));
    } else {
      signal = _mm256_blendv_pd(signal, _mm256_mul_pd(signal, _mm256_cvtps_pd(_mm_loadu_ps(prnu_gain + k))), lit);
      // Unlit lanes draw table 0 with no fraction (without the sky table: the scalar loop's sky branch).
      const __m256d mean = _mm256_blendv_pd(dark, _mm256_add_pd(signal, dark), lit);
      const __m256d bright = _mm256_cmp_pd(mean, one_normal_min, _CMP_GE_OQ);
      // The first word serves the table, the fraction and the sky table: not a group of bright lanes alone (the
      // Earth's disk, a flat field).
      const __m256i w0 = _mm256_movemask_pd(bright) != 0xf ? splitmix64_mix(_mm256_add_epi64(base, lane_counter[0]))
                                                           : _mm256_setzero_si256();
      const __m256d extra = _mm256_sub_pd(mean, dark);
      // The lanes the sky table serves: the sky, and the dim lit ones whose table would be dark + 0 (the glow's
      // wide faint band), which add the fraction's electrons to its deviate.
      const __m256d joint =
          sky_cells ? _mm256_or_pd(_mm256_xor_pd(lit, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))),
                                   _mm256_andnot_pd(bright, _mm256_and_pd(lit, _mm256_cmp_pd(extra, one, _CMP_LT_OQ))))
                    : zero;
      // The bright lanes clear of the full well: the charge and the read noise as one normal (one_normal_sum).
      const __m256d merged = _mm256_and_pd(bright, _mm256_cmp_pd(mean, merged_max, _CMP_LE_OQ));
      const unsigned joint_lanes = static_cast<unsigned>(_mm256_movemask_pd(joint));
      const unsigned merged_lanes = static_cast<unsigned>(_mm256_movemask_pd(merged));
      const unsigned apart = (joint_lanes | merged_lanes) ^ 0xfU;
      __m256d redo_apart = _mm256_cmp_pd(mean, too_large, _CMP_GT_OQ);
      __m256d redo_any = zero;  // whichever way the lane is drawn
      const __m256i w1 = lit_lanes != 0 || _mm256_movemask_pd(bright) != 0
                             ? splitmix64_mix(_mm256_add_epi64(base, lane_counter[1]))
                             : _mm256_setzero_si256();

      __m256d n = zero;  // the fraction's electrons
      if (_mm256_movemask_pd(bright) != 0xf) {
        const __m128i j = _mm_max_epi32(_mm_min_epi32(_mm256_cvttpd_epi32(extra), last_table), _mm_setzero_si128());
        const __m256d f = _mm256_sub_pd(extra, _mm256_cvtepi32_pd(j));
        // The fraction f above the table, by inversion from e^-f up to 3 (u beyond the fourth sum: redone).
        const __m256d with_fraction = _mm256_andnot_pd(bright, _mm256_cmp_pd(f, zero, _CMP_GT_OQ));
        const __m256d u1 = uniform52(w1);
        // P(0) = e^-f >= 1 - f: a uniform below that (less 2^-50 for the exponential's rounding) counts 0, as the
        // inversion would; the glow's faint band (f ~ 1e-6 to 0.1) mostly needs no inversion.
        const __m256d decided =
            _mm256_cmp_pd(u1, _mm256_sub_pd(_mm256_sub_pd(one, f), _mm256_set1_pd(0x1p-50)), _CMP_LT_OQ);
        if (_mm256_movemask_pd(_mm256_andnot_pd(decided, with_fraction)) != 0) {
          __m256d p = exp_neg_unit(f), cdf = p;
          for (int i = 1; i <= 3; ++i) {
            n = _mm256_add_pd(n, _mm256_and_pd(_mm256_cmp_pd(u1, cdf, _CMP_GE_OQ), one));
            p = _mm256_mul_pd(p, _mm256_div_pd(f, _mm256_set1_pd(static_cast<double>(i))));
            cdf = _mm256_add_pd(cdf, p);
          }
          redo_any = _mm256_and_pd(with_fraction, _mm256_cmp_pd(u1, cdf, _CMP_GE_OQ));
          n = _mm256_and_pd(n, with_fraction);
        }
        // The table of dark + j and its draw: the guide entry's k and the cumulative probabilities at k and k + 1,
        // one 32-byte load a lane: the scalar loop's first two steps.
        if ((static_cast<unsigned>(_mm256_movemask_pd(bright)) ^ 0xfU) & apart) {
          const __m256d u0 = uniform52(w0);
          const __m128i g = _mm256_cvttpd_epi32(_mm256_mul_pd(u0, _mm256_set1_pd(static_cast<double>(kGuideSize))));
          const __m128i gi = _mm_add_epi32(_mm_slli_epi32(j, 10), g);
          // Four entries (cdf at k, at k + 1, k, unused) transposed into one vector of each.
          const __m256d r0 = _mm256_load_pd(guide_entries + 4 * _mm_extract_epi32(gi, 0));
          const __m256d r1 = _mm256_load_pd(guide_entries + 4 * _mm_extract_epi32(gi, 1));
          const __m256d r2 = _mm256_load_pd(guide_entries + 4 * _mm_extract_epi32(gi, 2));
          const __m256d r3 = _mm256_load_pd(guide_entries + 4 * _mm_extract_epi32(gi, 3));
          const __m256d lo01 = _mm256_unpacklo_pd(r0, r1), lo23 = _mm256_unpacklo_pd(r2, r3);
          const __m256d hi01 = _mm256_unpackhi_pd(r0, r1), hi23 = _mm256_unpackhi_pd(r2, r3);
          const __m256d cdf_k = _mm256_permute2f128_pd(lo01, lo23, 0x20);
          const __m256d kt = _mm256_permute2f128_pd(lo01, lo23, 0x31);
          const __m256d cdf_k1 = _mm256_permute2f128_pd(hi01, hi23, 0x20);
          const __m256d past = _mm256_cmp_pd(cdf_k, u0, _CMP_LE_OQ);
          const __m256d further = _mm256_cmp_pd(cdf_k1, u0, _CMP_LE_OQ);
          redo_apart = _mm256_or_pd(redo_apart, _mm256_andnot_pd(bright, _mm256_and_pd(past, further)));
          e = _mm256_add_pd(_mm256_add_pd(kt, _mm256_and_pd(past, one)), n);
        }
      }

      // A mean of 30 or more: one normal, for the charge (random.hpp's one_normal_poisson) or, clear of the full well,
      // for the charge and the read noise together (one_normal_sum).
      __m256d v_merged = zero;
      if (_mm256_movemask_pd(bright) != 0) {
        __m256d accepted;
        const __m256d z = ziggurat(w1, layers, accepted);
        redo_any = _mm256_or_pd(redo_any, _mm256_andnot_pd(accepted, bright));
        if ((static_cast<unsigned>(_mm256_movemask_pd(bright)) & ~merged_lanes) != 0) {
          const __m256d s = _mm256_sqrt_pd(_mm256_sub_pd(mean, _mm256_set1_pd(5.0 / 36.0)));
          const __m256d skew = _mm256_div_pd(_mm256_sub_pd(_mm256_mul_pd(z, z), one), _mm256_set1_pd(6.0));
          const __m256d kb = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(mean, _mm256_mul_pd(s, z)), skew), half);
          const __m256d eb =
              _mm256_and_pd(_mm256_cvtepi32_pd(_mm256_cvttpd_epi32(kb)), _mm256_cmp_pd(kb, zero, _CMP_GT_OQ));
          e = _mm256_blendv_pd(e, eb, bright);
        }
        if (merged_lanes != 0) {
          const __m256d S2 = _mm256_add_pd(mean, read_var);
          const __m256d c = _mm256_div_pd(mean, _mm256_mul_pd(_mm256_set1_pd(6.0), S2));
          const __m256d sm = _mm256_sqrt_pd(_mm256_sub_pd(S2, _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), c), c)));
          const __m256d x = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(mean, _mm256_mul_pd(sm, z)),
                                                        _mm256_mul_pd(c, _mm256_sub_pd(_mm256_mul_pd(z, z), one))),
                                          dsnu);
          v_merged = _mm256_add_pd(_mm256_mul_pd(gain, x), offset);
        }
      }

      v = zero;
      if (apart != 0) {
        e = clamp(e, zero, full_well);
        e = _mm256_add_pd(e, dsnu);  // after the clamp, as the scalar loop
        w2 = splitmix64_mix(_mm256_add_epi64(base, lane_counter[2]));
        __m256d accepted;
        const __m256d z = ziggurat(w2, layers, accepted);
        v = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(gain, e), offset), _mm256_mul_pd(read, z));
        // A lane whose read-noise normal alone was rejected (most redone lanes: ~1.2 % of the normals) has its
        // charge right: only that normal continues, from the pixel's own stream, untouched until then as in
        // pixel<true>.
        read_rejected = (static_cast<unsigned>(_mm256_movemask_pd(accepted)) ^ 0xfU) & apart;
      }
      if (joint_lanes != 0) {
        const __m256d pattern = _mm256_add_pd(_mm256_mul_pd(gain, dsnu), offset);
        const __m256d v_joint =
            _mm256_add_pd(_mm256_add_pd(pattern, sky_quantile(w0, sky_cells)), _mm256_mul_pd(gain, n));
        v = _mm256_blendv_pd(v, v_joint, joint);
      }
      if (merged_lanes != 0) v = _mm256_blendv_pd(v, v_merged, merged);
      lanes |= static_cast<unsigned>(_mm256_movemask_pd(redo_any)) |
               (static_cast<unsigned>(_mm256_movemask_pd(redo_apart)) & apart);
    }
    const __m128i codes = _mm256_cvttpd_epi32(_mm256_add_pd(clamp(v, zero, top), half));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dn + k), _mm_packus_epi32(codes, codes));

    if ((lanes | read_rejected) == 0) continue;
    alignas(32) double e_lane[4];
    alignas(32) std::uint64_t w2_lane[4];
    _mm256_store_pd(e_lane, e);
    _mm256_store_si256(reinterpret_cast<__m256i*>(w2_lane), w2);
    for (int l = 0; l < 4; ++l) {
      if (lanes & (1U << l)) {
        dn[k + l] = pixel<true>(k + l, key, next_hot, all_on);
      } else if (read_rejected & (1U << l)) {
        MoreWords more(key, k + static_cast<std::size_t>(l));
        double value = K * e_lane[l] + offset_dn;
        value += read_dn * normal->from(w2_lane[l], more);
        dn[k + l] = code(value);
      }
    }
  }
  for (; k < k1; ++k) dn[k] = pixel<true>(k, key, next_hot, all_on);
}

}  // namespace starfix::render

#else

namespace starfix::render {
bool SensorNoise::PixelLoop::STARFIX_NOISE_HAS() {
  return false;
}
void SensorNoise::PixelLoop::STARFIX_NOISE_RUN(std::size_t k0, std::size_t k1, std::uint64_t key,
                                               const HotPixel* next_hot) const {
  run<true>(k0, k1, key, next_hot, NoiseOptions{});
}
}  // namespace starfix::render

#endif
