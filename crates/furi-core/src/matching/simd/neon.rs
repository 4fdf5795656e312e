//! [`Lanes`] for aarch64 Advanced SIMD (NEON): 4 reference frames per vector, one
//! session frame per pass (it is tested under emulation, not measured, so it takes
//! the simplest shape of the sweep). Masks are vectors of all-ones lanes.

use std::arch::aarch64::*;

use super::Workspace;
use super::lanes::{Lanes, entry_points, load_and_store, one_instruction_each};
use super::sweep;

const W: usize = 4;

/// The proof that this CPU has Advanced SIMD: made only by [`Neon::new`].
#[derive(Clone, Copy)]
pub(super) struct Neon(());

impl Neon {
    pub(super) fn new() -> Option<Self> {
        // Part of the aarch64 baseline; asked all the same, so that the proof is
        // the CPU's word.
        std::arch::is_aarch64_feature_detected!("neon").then_some(Neon(()))
    }
}

#[target_feature(enable = "neon")]
#[inline]
fn exact_less(a: float32x4_t, la: float32x4_t, b: float32x4_t, lb: float32x4_t) -> uint32x4_t {
    let less_low = vcltq_f64(
        vmulq_f64(
            vcvt_f64_f32(vget_low_f32(a)),
            vcvt_f64_f32(vget_low_f32(lb)),
        ),
        vmulq_f64(
            vcvt_f64_f32(vget_low_f32(b)),
            vcvt_f64_f32(vget_low_f32(la)),
        ),
    );
    let less_high = vcltq_f64(
        vmulq_f64(vcvt_high_f64_f32(a), vcvt_high_f64_f32(lb)),
        vmulq_f64(vcvt_high_f64_f32(b), vcvt_high_f64_f32(la)),
    );
    vcombine_u32(vmovn_u64(less_low), vmovn_u64(less_high))
}

/// Lane t's flag as bit t.
#[target_feature(enable = "neon")]
#[inline]
fn bits(m: uint32x4_t) -> u32 {
    let lane_bit = [1u32, 2, 4, 8];
    // SAFETY: `lane_bit` holds the four lanes read.
    vaddvq_u32(vandq_u32(m, unsafe { vld1q_u32(lane_bit.as_ptr()) }))
}

impl Lanes for Neon {
    const W: usize = W;
    const PASS: usize = 1;
    const FUSED_DIMS: usize = usize::MAX;

    type V = float32x4_t;
    type Mask = uint32x4_t;

    load_and_store!(vld1q_f32, vst1q_f32);
    entry_points!("neon");

    #[inline(always)]
    fn lane_numbers(self) -> float32x4_t {
        self.load(&[0.0, 1.0, 2.0, 3.0], 0)
    }
    #[inline(always)]
    fn min(self, a: float32x4_t, b: float32x4_t) -> float32x4_t {
        // Not FMIN, which would let a NaN replace.
        self.select(self.lt(a, b), b, a)
    }

    // (FMAX keeps a NaN, and the sums it clamps are never -0: they start from
    // |r|^2 + |s|^2 >= +0, and a fused multiply-add that rounds to zero gives +0.)
    one_instruction_each! {
        splat(x: f32) -> float32x4_t = vdupq_n_f32(x);
        add(a: float32x4_t, b: float32x4_t) -> float32x4_t = vaddq_f32(a, b);
        sub(a: float32x4_t, b: float32x4_t) -> float32x4_t = vsubq_f32(a, b);
        mul(a: float32x4_t, b: float32x4_t) -> float32x4_t = vmulq_f32(a, b);
        mul_add(a: float32x4_t, b: float32x4_t, c: float32x4_t) -> float32x4_t = vfmaq_f32(c, a, b);
        clamp_cancellation(v: float32x4_t) -> float32x4_t = vmaxq_f32(vdupq_n_f32(0.0), v);
        shift1(cur: float32x4_t, before: float32x4_t) -> float32x4_t = vextq_f32::<3>(before, cur);
        shift2(cur: float32x4_t, before: float32x4_t) -> float32x4_t = vextq_f32::<2>(before, cur);
        eq(a: float32x4_t, b: float32x4_t) -> uint32x4_t = vceqq_f32(a, b);
        lt(a: float32x4_t, b: float32x4_t) -> uint32x4_t = vcltq_f32(a, b);
        and(a: uint32x4_t, b: uint32x4_t) -> uint32x4_t = vandq_u32(a, b);
        or(a: uint32x4_t, b: uint32x4_t) -> uint32x4_t = vorrq_u32(a, b);
        bits(m: uint32x4_t) -> u32 = bits(m);
        select(m: uint32x4_t, keep: float32x4_t, take: float32x4_t) -> float32x4_t = vbslq_f32(m, take, keep);
        exact_less(a: float32x4_t, la: float32x4_t, b: float32x4_t, lb: float32x4_t) -> uint32x4_t = exact_less(a, la, b, lb);
    }
}
