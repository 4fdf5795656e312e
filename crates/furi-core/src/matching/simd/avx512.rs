//! [`Lanes`] for AVX-512F: 16 reference frames per vector, two session frames per
//! pass; above [`FUSED_DIMS`] dimensions the local costs of a group are computed
//! first, into the tile. Masks are mask registers.

use std::arch::x86_64::*;

use super::Workspace;
use super::lanes::{Lanes, entry_points, load_and_store, one_instruction_each};
use super::sweep;

const W: usize = super::MAX_LANES;

/// Up to this many dimensions the local costs are cheap, and are computed inside
/// the recurrence's loop instead of ahead of it (faster there, measured: storing and
/// reloading them costs more than they do).
const FUSED_DIMS: usize = 3;

/// The proof that this CPU has AVX-512F: made only by [`Avx512::new`].
#[derive(Clone, Copy)]
pub(super) struct Avx512(());

impl Avx512 {
    pub(super) fn new() -> Option<Self> {
        is_x86_feature_detected!("avx512f").then_some(Avx512(()))
    }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn exact_less(a: __m512, la: __m512, b: __m512, lb: __m512) -> __mmask16 {
    let high = |v: __m512| _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v)));
    let (a_low, la_low) = (_mm512_castps512_ps256(a), _mm512_castps512_ps256(la));
    let (b_low, lb_low) = (_mm512_castps512_ps256(b), _mm512_castps512_ps256(lb));
    let (a_high, la_high, b_high, lb_high) = (high(a), high(la), high(b), high(lb));
    let less_low = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(
        _mm512_mul_pd(_mm512_cvtps_pd(a_low), _mm512_cvtps_pd(lb_low)),
        _mm512_mul_pd(_mm512_cvtps_pd(b_low), _mm512_cvtps_pd(la_low)),
    );
    let less_high = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(
        _mm512_mul_pd(_mm512_cvtps_pd(a_high), _mm512_cvtps_pd(lb_high)),
        _mm512_mul_pd(_mm512_cvtps_pd(b_high), _mm512_cvtps_pd(la_high)),
    );
    __mmask16::from(less_low) | __mmask16::from(less_high) << 8
}

/// `cur` moved up `BY` lanes, the lanes below 0 taken from `before`.
#[target_feature(enable = "avx512f")]
#[inline]
fn shift<const BY: i32>(cur: __m512, before: __m512) -> __m512 {
    let (c, p) = (_mm512_castps_si512(cur), _mm512_castps_si512(before));
    _mm512_castsi512_ps(_mm512_alignr_epi32::<BY>(c, p))
}

impl Lanes for Avx512 {
    const W: usize = W;
    const PASS: usize = 2;
    const FUSED_DIMS: usize = FUSED_DIMS;

    type V = __m512;
    type Mask = __mmask16;

    load_and_store!(_mm512_loadu_ps, _mm512_storeu_ps);
    entry_points!("avx512f");

    #[inline(always)]
    fn and(self, a: __mmask16, b: __mmask16) -> __mmask16 {
        a & b
    }
    #[inline(always)]
    fn or(self, a: __mmask16, b: __mmask16) -> __mmask16 {
        a | b
    }
    #[inline(always)]
    fn bits(self, m: __mmask16) -> u32 {
        u32::from(m)
    }

    // (VMINPS is `a < b ? a : b`, VMAXPS(0, x) is `0 > x ? 0 : x`.)
    one_instruction_each! {
        splat(x: f32) -> __m512 = _mm512_set1_ps(x);
        lane_numbers() -> __m512 = _mm512_setr_ps(
            0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
        );
        add(a: __m512, b: __m512) -> __m512 = _mm512_add_ps(a, b);
        sub(a: __m512, b: __m512) -> __m512 = _mm512_sub_ps(a, b);
        mul(a: __m512, b: __m512) -> __m512 = _mm512_mul_ps(a, b);
        mul_add(a: __m512, b: __m512, c: __m512) -> __m512 = _mm512_fmadd_ps(a, b, c);
        min(a: __m512, b: __m512) -> __m512 = _mm512_min_ps(a, b);
        clamp_cancellation(v: __m512) -> __m512 = _mm512_max_ps(_mm512_setzero_ps(), v);
        shift1(cur: __m512, before: __m512) -> __m512 = shift::<15>(cur, before);
        shift2(cur: __m512, before: __m512) -> __m512 = shift::<14>(cur, before);
        eq(a: __m512, b: __m512) -> __mmask16 = _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(a, b);
        lt(a: __m512, b: __m512) -> __mmask16 = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b);
        select(m: __mmask16, keep: __m512, take: __m512) -> __m512 = _mm512_mask_blend_ps(m, keep, take);
        exact_less(a: __m512, la: __m512, b: __m512, lb: __m512) -> __mmask16 = exact_less(a, la, b, lb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[ignore = "needs a CPU with AVX-512F: run with --ignored on one (fails where it is missing); the sweep it runs is tested on every CPU through the portable lanes"]
    fn the_avx512_lanes_decide_as_the_scalar_rule() {
        let isa = Avx512::new().expect("this CPU has no AVX-512F");
        sweep::tests::the_lanes_decide_as_the_scalar_rule(isa, 77);
    }
}
