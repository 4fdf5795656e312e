//! [`Lanes`] for AVX2 with FMA: 8 reference frames per vector, two session frames
//! per pass, local costs always inside the pass; masks are vectors of all-ones
//! lanes.

use std::arch::x86_64::*;

use super::Workspace;
use super::lanes::{Lanes, entry_points, load_and_store, one_instruction_each};
use super::sweep;

const W: usize = 8;

/// The proof that this CPU has AVX2 and FMA: made only by [`Avx2::new`].
#[derive(Clone, Copy)]
pub(super) struct Avx2(());

impl Avx2 {
    pub(super) fn new() -> Option<Self> {
        let has = is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
        has.then_some(Avx2(()))
    }
}

/// `cur` moved up `BYTES / 4` lanes, the lanes below 0 taken from `before`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn shift_by<const BYTES: i32>(cur: __m256, before: __m256) -> __m256 {
    let (c, p) = (_mm256_castps_si256(cur), _mm256_castps_si256(before));
    // [before's high half, cur's low half], so that each 128-bit half of the byte
    // alignment sees the four floats below it.
    let below = _mm256_permute2x128_si256::<0x21>(p, c);
    _mm256_castsi256_ps(_mm256_alignr_epi8::<BYTES>(c, below))
}

#[target_feature(enable = "avx2,fma")]
#[inline]
fn exact_less(a: __m256, la: __m256, b: __m256, lb: __m256) -> __m256 {
    let (a_low, la_low) = (_mm256_castps256_ps128(a), _mm256_castps256_ps128(la));
    let (b_low, lb_low) = (_mm256_castps256_ps128(b), _mm256_castps256_ps128(lb));
    let (a_high, la_high) = (
        _mm256_extractf128_ps::<1>(a),
        _mm256_extractf128_ps::<1>(la),
    );
    let (b_high, lb_high) = (
        _mm256_extractf128_ps::<1>(b),
        _mm256_extractf128_ps::<1>(lb),
    );
    let less_low = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(
        _mm256_mul_pd(_mm256_cvtps_pd(a_low), _mm256_cvtps_pd(lb_low)),
        _mm256_mul_pd(_mm256_cvtps_pd(b_low), _mm256_cvtps_pd(la_low)),
    ));
    let less_high = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(
        _mm256_mul_pd(_mm256_cvtps_pd(a_high), _mm256_cvtps_pd(lb_high)),
        _mm256_mul_pd(_mm256_cvtps_pd(b_high), _mm256_cvtps_pd(la_high)),
    ));
    // The eight lane bits back to a lane mask.
    let bits = _mm256_set1_epi32(less_low | less_high << 4);
    let lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    _mm256_castsi256_ps(_mm256_cmpeq_epi32(
        _mm256_and_si256(bits, lane_bit),
        lane_bit,
    ))
}

impl Lanes for Avx2 {
    const W: usize = W;
    const PASS: usize = 2;
    const FUSED_DIMS: usize = usize::MAX;

    type V = __m256;
    type Mask = __m256;

    load_and_store!(_mm256_loadu_ps, _mm256_storeu_ps);
    entry_points!("avx2,fma");

    // (MINPS is `a < b ? a : b`, MAXPS(0, x) is `0 > x ? 0 : x`.)
    one_instruction_each! {
        splat(x: f32) -> __m256 = _mm256_set1_ps(x);
        lane_numbers() -> __m256 = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        add(a: __m256, b: __m256) -> __m256 = _mm256_add_ps(a, b);
        sub(a: __m256, b: __m256) -> __m256 = _mm256_sub_ps(a, b);
        mul(a: __m256, b: __m256) -> __m256 = _mm256_mul_ps(a, b);
        mul_add(a: __m256, b: __m256, c: __m256) -> __m256 = _mm256_fmadd_ps(a, b, c);
        min(a: __m256, b: __m256) -> __m256 = _mm256_min_ps(a, b);
        clamp_cancellation(v: __m256) -> __m256 = _mm256_max_ps(_mm256_setzero_ps(), v);
        shift1(cur: __m256, before: __m256) -> __m256 = shift_by::<12>(cur, before);
        shift2(cur: __m256, before: __m256) -> __m256 = shift_by::<8>(cur, before);
        eq(a: __m256, b: __m256) -> __m256 = _mm256_cmp_ps::<_CMP_EQ_OQ>(a, b);
        lt(a: __m256, b: __m256) -> __m256 = _mm256_cmp_ps::<_CMP_LT_OQ>(a, b);
        and(a: __m256, b: __m256) -> __m256 = _mm256_and_ps(a, b);
        or(a: __m256, b: __m256) -> __m256 = _mm256_or_ps(a, b);
        bits(m: __m256) -> u32 = _mm256_movemask_ps(m) as u32;
        select(m: __m256, keep: __m256, take: __m256) -> __m256 = _mm256_blendv_ps(keep, take, m);
        exact_less(a: __m256, la: __m256, b: __m256, lb: __m256) -> __m256 = exact_less(a, la, b, lb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[ignore = "needs a CPU with AVX2 and FMA: run with --ignored on one (fails where they are missing)"]
    fn the_avx2_lanes_decide_as_the_scalar_rule() {
        let isa = Avx2::new().expect("this CPU has no AVX2 and FMA");
        sweep::tests::the_lanes_decide_as_the_scalar_rule(isa, 78);
    }
}
