//! The aarch64 Advanced SIMD (NEON) sweep: 4 reference frames per vector, one
//! session frame per pass, the scalar kernel's divisions in every cell. Simpler than
//! the x86 paths on purpose: it cannot be measured or tested on the x86 machines
//! this project is benchmarked on, and the division is cheap on aarch64 cores.

use std::arch::aarch64::*;

use super::{FRONT, Workspace};

const W: usize = 4;

/// Session frames per pass.
pub(super) const GROUP: usize = 1;

/// The column of the one session frame given by `queries` (`write_queries`).
#[target_feature(enable = "neon")]
pub(super) fn sweep(ws: &mut Workspace, queries: &[f32], ends: &mut [(f32, f32)]) {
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
    let one = vdupq_n_f32(1.0);
    let two = vdupq_n_f32(2.0);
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
            // Predecessor weights are stored + 2 (`ColumnState::onward`), diag's
            // candidate weight; the long steps' are one more.
            let diag = plus_twice(load(&prev.cost, 1), d);
            let diag_weight = load(&prev.onward, 1);
            let long_session = vaddq_f32(plus_twice(load(&prev2.cost, 1), load(&prev.local, 0)), d);
            let long_session_weight = vaddq_f32(load(&prev2.onward, 1), one);
            let long_reference = vaddq_f32(plus_twice(load(&prev.cost, 2), local_left), d);
            let long_reference_weight = vaddq_f32(load(&prev.onward, 2), one);

            let diag_norm = vdivq_f32(diag, diag_weight);
            let session_norm = vdivq_f32(long_session, long_session_weight);
            let less = vcltq_f32(session_norm, diag_norm);
            let best = vbslq_f32(less, long_session, diag);
            let best_weight = vbslq_f32(less, long_session_weight, diag_weight);
            let best_norm = vbslq_f32(less, session_norm, diag_norm);
            let less = vcltq_f32(vdivq_f32(long_reference, long_reference_weight), best_norm);
            let best = vbslq_f32(less, long_reference, best);
            let best_weight = vbslq_f32(less, long_reference_weight, best_weight);

            if b == end_block {
                let (mut cost, mut weight) = ([0.0f32; W], [0.0f32; W]);
                vst1q_f32(cost.as_mut_ptr(), best);
                vst1q_f32(weight.as_mut_ptr(), best_weight);
                if let (Some(end), Some(&c), Some(&w)) =
                    (ends.first_mut(), cost.get(end_lane), weight.get(end_lane))
                {
                    *end = (c, w);
                }
            }
            vst1q_f32(last.cost.as_mut_ptr().add(x0), best);
            vst1q_f32(
                last.onward.as_mut_ptr().add(x0),
                vaddq_f32(best_weight, two),
            );
            vst1q_f32(last.local.as_mut_ptr().add(x0), d);
        }
    }
}
