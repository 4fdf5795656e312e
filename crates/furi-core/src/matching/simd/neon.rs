//! The aarch64 Advanced SIMD (NEON) sweep: 4 reference frames per vector, one
//! session frame per pass. Simpler than the x86 paths on purpose (it is tested under
//! emulation, not measured): blocks whose candidates share their start take the
//! smallest cost, as there, and the others the scalar's exact comparisons in f64
//! (see [`super::decide`]).

use std::arch::aarch64::*;

use super::{FRONT, Workspace};

const W: usize = 4;

/// Session frames per pass.
pub(super) const GROUP: usize = 1;

/// The column of the one session frame given by `queries` (`write_queries`),
/// session frame `frame`.
#[target_feature(enable = "neon")]
pub(super) fn sweep(ws: &mut Workspace, queries: &[f32], ends: &mut [(f32, f32)], frame: usize) {
    if !ws.fits(queries, ends, 1, 0) {
        return;
    }
    let Workspace {
        m,
        dims,
        reference,
        norms,
        prev,
        prev2,
        last,
        ..
    } = ws;
    let (m, dims) = (*m, *dims);
    let blocks = m.div_ceil(W);
    let end_block = (m - 1) / W;
    let end_lane = (m - 1) % W;
    let two = vdupq_n_f32(2.0);
    let lanes = {
        let lanes = [0.0f32, 1.0, 2.0, 3.0];
        // SAFETY: `lanes` holds W floats.
        unsafe { vld1q_f32(lanes.as_ptr()) }
    };
    // The local costs of the block before (frame -1 is padding, infinite).
    let mut locals_before = vdupq_n_f32(f32::INFINITY);
    for b in 0..blocks {
        let j0 = b * W;
        let x0 = j0 + FRONT;
        // SAFETY (every load and store below): `Workspace::new` made each column
        // array FRONT + stride long, the norms stride long and the reference
        // dims x stride, so x0 - 2 >= 0, x0 + W <= FRONT + stride, j0 + W <= stride and,
        // W dividing the reference's blocks, `Workspace::offset(dims, j0, k)` + W
        // <= dims x stride.
        unsafe {
            // The scalar kernel's `squared_distances`: |r|^2 + |s|^2, one fused
            // multiply-add of r_k (-2 s_k) per dimension, then max(0, x) (NaN kept).
            let (frame_norm, minus_twice) = queries.split_first().unwrap_or((&0.0, &[]));
            let mut d = vaddq_f32(vld1q_f32(norms.as_ptr().add(j0)), vdupq_n_f32(*frame_norm));
            for (k, &s) in minus_twice.iter().enumerate() {
                let r = vld1q_f32(reference.as_ptr().add(Workspace::offset(dims, j0, k)));
                d = vfmaq_f32(d, r, vdupq_n_f32(s));
            }
            let d = vmaxq_f32(vdupq_n_f32(0.0), d);
            let local_left = vextq_f32::<3>(locals_before, d);
            locals_before = d;
            // c + 2 d in one rounding, as the scalar's c + 2.0 * d (doubling is exact).
            let plus_twice = |c: float32x4_t, d: float32x4_t| vfmaq_f32(c, two, d);
            let load = |v: &[f32], back: usize| vld1q_f32(v.as_ptr().add(x0 - back));
            let diag = (plus_twice(load(&prev.cost, 1), d), load(&prev.start, 1));
            let long_session = (
                vaddq_f32(plus_twice(load(&prev2.cost, 1), load(&prev.local, 0)), d),
                load(&prev2.start, 1),
            );
            let long_reference = (
                vaddq_f32(plus_twice(load(&prev.cost, 2), local_left), d),
                load(&prev.start, 2),
            );
            // Path weights (i + 1) - s + (j + 1) at lane t: (i + j0 + 2 + t) - s.
            let base = vaddq_f32(lanes, vdupq_n_f32((frame + j0 + 2) as f32));
            let (best, best_start) = choose(diag, long_session, long_reference, base);

            if b == end_block {
                let (mut cost, mut start) = ([0.0f32; W], [0.0f32; W]);
                vst1q_f32(cost.as_mut_ptr(), best);
                vst1q_f32(start.as_mut_ptr(), best_start);
                if let (Some(end), Some(&c), Some(&s)) =
                    (ends.first_mut(), cost.get(end_lane), start.get(end_lane))
                {
                    *end = (c, s);
                }
            }
            vst1q_f32(last.cost.as_mut_ptr().add(x0), best);
            vst1q_f32(last.start.as_mut_ptr().add(x0), best_start);
            vst1q_f32(last.local.as_mut_ptr().add(x0), d);
        }
    }
}

/// The scalar kernel's choice (`kernel::choose_step`) in every lane: candidates as
/// (cost, start), `base` - start the path weight.
#[target_feature(enable = "neon")]
#[inline]
fn choose(
    diag: (float32x4_t, float32x4_t),
    long_session: (float32x4_t, float32x4_t),
    long_reference: (float32x4_t, float32x4_t),
    base: float32x4_t,
) -> (float32x4_t, float32x4_t) {
    let same_start = vandq_u32(
        vceqq_f32(diag.1, long_session.1),
        vceqq_f32(diag.1, long_reference.1),
    );
    if vminvq_u32(same_start) == u32::MAX {
        // Equal weights: the smallest cost (a NaN never replaces, as in the rule;
        // FMIN would let it), diag's start.
        let less = |a: float32x4_t, b: float32x4_t| vbslq_f32(vcltq_f32(a, b), a, b);
        return (less(long_reference.0, less(long_session.0, diag.0)), diag.1);
    }
    let weight = |start: float32x4_t| vsubq_f32(base, start);
    let (diag_weight, session_weight, reference_weight) = (
        weight(diag.1),
        weight(long_session.1),
        weight(long_reference.1),
    );
    let less = exact_less(long_session.0, session_weight, diag.0, diag_weight);
    let best = vbslq_f32(less, long_session.0, diag.0);
    let best_start = vbslq_f32(less, long_session.1, diag.1);
    let best_weight = vbslq_f32(less, session_weight, diag_weight);
    let less = exact_less(long_reference.0, reference_weight, best, best_weight);
    (
        vbslq_f32(less, long_reference.0, best),
        vbslq_f32(less, long_reference.1, best_start),
    )
}

/// `kernel::normalised_less(a, la, b, lb)` in every lane: the costs and weights
/// widened to f64 (exactly), the products exact, compared.
#[target_feature(enable = "neon")]
#[inline]
fn exact_less(a: float32x4_t, la: float32x4_t, b: float32x4_t, lb: float32x4_t) -> uint32x4_t {
    let low = |v: float32x4_t| vcvt_f64_f32(vget_low_f32(v));
    let high = |v: float32x4_t| vcvt_high_f64_f32(v);
    let less_low = vcltq_f64(vmulq_f64(low(a), low(lb)), vmulq_f64(low(b), low(la)));
    let less_high = vcltq_f64(vmulq_f64(high(a), high(lb)), vmulq_f64(high(b), high(la)));
    vcombine_u32(vmovn_u64(less_low), vmovn_u64(less_high))
}
