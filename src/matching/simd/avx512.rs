//! The AVX-512F sweep: 16 reference frames per vector, several session frames per
//! pass over the reference.
//!
//! A pass computes the columns of [`group`] consecutive session frames block by block:
//! for a block of 16 reference frames, column i, then i + 1 (which reads column i's
//! block and the previous block's last lanes, both still in registers), and so on.
//! Only the group's last two columns go to memory, so the working arrays (larger
//! than L1 for a 20 s reference) are streamed once per group instead of once per
//! session frame.

use std::arch::x86_64::*;

use super::Workspace;
use super::decide::UNDECIDED_UP_TO;
use crate::matching::kernel::PAD;

const W: usize = 16;

/// Session frames per pass: 4 halves the memory traffic of 2, which pays when the
/// local cost streams many dimensions; with few, the shorter dependency chain
/// through a block's columns (each reads the one before) is faster (measured).
pub(super) fn group(dims: usize) -> usize {
    if dims <= 4 { 2 } else { 4 }
}

/// Columns of the session frames in `frames` (one per entry of `ends`); see the
/// module doc. Weights make the recurrence independent of the frames' indices.
/// With `fast`, comparisons are decided without dividing where [`super::decide`]
/// allows it (the caller has checked the data).
#[target_feature(enable = "avx512f")]
pub(super) fn sweep(ws: &mut Workspace, frames: &[f32], ends: &mut [(f32, f32)], fast: bool) {
    // Instances for the common dimensions let the compiler keep the reference block
    // in registers across the group's columns.
    macro_rules! dispatch {
        ($f:literal) => {
            match (ws.dims, fast) {
                (1, true) => sweep_n::<$f, 1, true>(ws, frames, ends),
                (2, true) => sweep_n::<$f, 2, true>(ws, frames, ends),
                (3, true) => sweep_n::<$f, 3, true>(ws, frames, ends),
                (_, true) => sweep_n::<$f, 0, true>(ws, frames, ends),
                (1, false) => sweep_n::<$f, 1, false>(ws, frames, ends),
                (2, false) => sweep_n::<$f, 2, false>(ws, frames, ends),
                (3, false) => sweep_n::<$f, 3, false>(ws, frames, ends),
                (_, false) => sweep_n::<$f, 0, false>(ws, frames, ends),
            }
        };
    }
    if ends.len() == 4 {
        dispatch!(4)
    } else if ends.len() == 2 {
        dispatch!(2)
    } else {
        dispatch!(1)
    }
}

/// One column's block: its cost and weight vectors.
#[derive(Clone, Copy)]
struct Cells {
    cost: __m512,
    weight: __m512,
}

/// `F` session frames per pass (1, 2 or 4); `D` the dimensions if fixed, 0 for any.
#[target_feature(enable = "avx512f")]
#[inline(never)]
fn sweep_n<const F: usize, const D: usize, const FAST: bool>(
    ws: &mut Workspace,
    frames: &[f32],
    ends: &mut [(f32, f32)],
) {
    const { assert!(F == 1 || F == 2 || F == 4) };
    if !ws.fits(frames, ends, F, D) {
        return;
    }
    let Workspace {
        m,
        dims,
        stride,
        reference,
        prev,
        prev2,
        last,
        last2,
    } = ws;
    let (m, dims, stride) = (*m, *dims, *stride);
    // Whole blocks up to the last reference frame; lanes past it are never read.
    let blocks = m.div_ceil(W);
    let end_block = (m - 1) / W;
    let end_lane = (m - 1) % W;
    let lanes_past_end = (blocks * W - m) as u32;
    let one = _mm512_set1_ps(1.0);
    let two = _mm512_set1_ps(2.0);
    let three = _mm512_set1_ps(3.0);
    let inf = _mm512_set1_ps(f32::INFINITY);

    // The block before block 0 as seen by a column of the group: its last two lanes
    // are padding indices 0 and 1, a free start (cost 0, weight 0, kept as 0 + 3)
    // after the unreachable index 0.
    let pad_block = Cells {
        cost: _mm512_mask_mov_ps(inf, 1 << 15, _mm512_setzero_ps()),
        weight: three,
    };
    let mut before = [pad_block; F];
    // 2 x local cost of the block before, for each column (padding is infinite).
    let mut twice_before = [inf; F];

    for b in 0..blocks {
        let j0 = b * W;
        let x0 = j0 + PAD;
        let care: __mmask16 = if b + 1 == blocks {
            u16::MAX >> lanes_past_end
        } else {
            u16::MAX
        };
        // SAFETY (every load and store below): `Workspace::new` made each column
        // array PAD + stride long and the reference dims x stride, so x0 - 2 >= 0,
        // x0 + W <= PAD + stride and k * stride + j0 + W <= dims * stride.
        unsafe {
            let ref_at = |k: usize| _mm512_loadu_ps(reference.as_ptr().add(k * stride + j0));
            // The group's local costs, dimension by dimension for all columns at once:
            // each column's sum is one chain of dependent additions, and
            // interleaving the columns' chains hides their latency.
            let locals = local_costs::<F, D>(ref_at, frames, dims);
            // Column i0 - 1 at x - 1 and x - 2, column i0 - 2 at x - 1, 2 x local cost
            // of column i0 - 1 at x.
            let load = |v: &Vec<f32>, back: usize| _mm512_loadu_ps(v.as_ptr().add(x0 - back));
            // Predecessor cells carry weight + 3 (`ColumnState::onward`).
            let mut up_left = Cells {
                cost: load(&prev.cost, 1),
                weight: load(&prev.onward, 1),
            };
            let mut up_left2 = Cells {
                cost: load(&prev.cost, 2),
                weight: load(&prev.onward, 2),
            };
            let mut up2_left = Cells {
                cost: load(&prev2.cost, 1),
                weight: load(&prev2.onward, 1),
            };
            let mut twice_up = load(&prev.twice, 0);
            let mut cells = [pad_block; F];
            let mut twices = [inf; F];
            // One column of the group; a macro so that `f` is a constant and the
            // arrays above stay in registers.
            macro_rules! column {
                ($f:expr) => {{
                    let f: usize = $f;
                    if f > 0 {
                        // The previous column of the group, moved up one and two lanes.
                        up2_left = up_left;
                        up_left = shift(cells[f - 1], before[f - 1], 1);
                        up_left2 = shift(cells[f - 1], before[f - 1], 2);
                        twice_up = twices[f - 1];
                    }
                    let d = locals[f];
                    let twice = _mm512_mul_ps(two, d);
                    twices[f] = twice;
                    let twice_left = _mm512_castsi512_ps(_mm512_alignr_epi32::<15>(
                        _mm512_castps_si512(twice),
                        _mm512_castps_si512(twice_before[f]),
                    ));
                    // Candidate weights w + 2 (diag) and w + 3 (the others).
                    let diag = Cells {
                        cost: _mm512_add_ps(up_left.cost, twice),
                        weight: _mm512_sub_ps(up_left.weight, one),
                    };
                    let long_session = Cells {
                        cost: _mm512_add_ps(_mm512_add_ps(up2_left.cost, twice_up), d),
                        weight: up2_left.weight,
                    };
                    let long_reference = Cells {
                        cost: _mm512_add_ps(_mm512_add_ps(up_left2.cost, twice_left), d),
                        weight: up_left2.weight,
                    };
                    let best = choose::<FAST>(diag, long_session, long_reference, care);
                    if b == end_block {
                        ends[f] = (lane(best.cost, end_lane), lane(best.weight, end_lane));
                    }
                    cells[f] = Cells {
                        cost: best.cost,
                        weight: _mm512_add_ps(best.weight, three),
                    };
                }};
            }
            column!(0);
            if F > 1 {
                column!(1);
            }
            if F > 2 {
                column!(2);
                column!(3);
            }
            before = cells;
            twice_before = twices;
            let store = |v: &mut Vec<f32>, x: __m512| _mm512_storeu_ps(v.as_mut_ptr().add(x0), x);
            let (c_last, c_last2) = (cells[F - 1], cells[F.saturating_sub(2)]);
            store(&mut last.cost, c_last.cost);
            store(&mut last.onward, c_last.weight);
            store(&mut last.twice, twices[F - 1]);
            if F > 1 {
                store(&mut last2.cost, c_last2.cost);
                store(&mut last2.onward, c_last2.weight);
            }
        }
    }
}

/// Squared distances of the block's reference frames to each of the `F` session
/// frames (rows of `frames`), each summed over the dimensions in order. `D` is the
/// dimension count if fixed at compile time, 0 otherwise.
#[target_feature(enable = "avx512f")]
#[inline]
fn local_costs<const F: usize, const D: usize>(
    ref_at: impl Fn(usize) -> __m512,
    frames: &[f32],
    dims: usize,
) -> [__m512; F] {
    let mut d = [_mm512_setzero_ps(); F];
    let dims = if D == 0 { dims } else { D };
    for k in 0..dims {
        let r = ref_at(k);
        for (f, d) in d.iter_mut().enumerate() {
            let s = frames.get(f * dims + k).copied().unwrap_or(0.0);
            let t = _mm512_sub_ps(r, _mm512_set1_ps(s));
            let t = _mm512_mul_ps(t, t);
            // 0 + t is t exactly (t >= 0), so the first term needs no addition.
            *d = if k == 0 { t } else { _mm512_add_ps(*d, t) };
        }
    }
    d
}

/// `cur` moved up `by` lanes (1 or 2), the lanes below 0 taken from `before`.
#[target_feature(enable = "avx512f")]
#[inline]
fn shift(cur: Cells, before: Cells, by: usize) -> Cells {
    let s = |c: __m512, p: __m512| {
        let (c, p) = (_mm512_castps_si512(c), _mm512_castps_si512(p));
        _mm512_castsi512_ps(if by == 1 {
            _mm512_alignr_epi32::<15>(c, p)
        } else {
            _mm512_alignr_epi32::<14>(c, p)
        })
    };
    Cells {
        cost: s(cur.cost, before.cost),
        weight: s(cur.weight, before.weight),
    }
}

/// Lane `i` of `v`.
#[target_feature(enable = "avx512f")]
#[inline]
fn lane(v: __m512, i: usize) -> f32 {
    let mut out = [0.0f32; W];
    // SAFETY: `out` holds W floats.
    unsafe { _mm512_storeu_ps(out.as_mut_ptr(), v) };
    out.get(i).copied().unwrap_or(f32::INFINITY)
}

/// The scalar kernel's choice: diag, replaced by long session if its normalised
/// cost is lower, replaced by long reference if lower still (strict `<`).
#[target_feature(enable = "avx512f")]
#[inline]
fn choose<const FAST: bool>(
    diag: Cells,
    long_session: Cells,
    long_reference: Cells,
    care: __mmask16,
) -> Cells {
    if FAST {
        let (less, decided) = cross(long_session, diag);
        let best = blend(less, diag, long_session);
        let (less2, decided2) = cross(long_reference, best);
        if decided & decided2 & care == care {
            return blend(less2, best, long_reference);
        }
        // An infinite candidate is never less, which settles unreachable cells (two
        // infinite candidates, diff = 0); the rule already gives "not less" for an
        // infinite candidate against a finite one, so `less` needs no change.
        let infinite =
            |c: Cells| _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(c.cost, _mm512_set1_ps(f32::INFINITY));
        if (decided | infinite(long_session)) & (decided2 | infinite(long_reference)) & care == care
        {
            return blend(less2, best, long_reference);
        }
    }
    let norm = |c: Cells| _mm512_div_ps(c.cost, c.weight);
    let diag_norm = norm(diag);
    let session_norm = norm(long_session);
    let less = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(session_norm, diag_norm);
    let best = blend(less, diag, long_session);
    let best_norm = _mm512_mask_blend_ps(less, diag_norm, session_norm);
    let less2 = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(norm(long_reference), best_norm);
    blend(less2, best, long_reference)
}

/// Lanes where `a` is surely less than `b` by normalised cost, and lanes where the
/// cross-product rule of [`super::decide`] settles the comparison either way.
#[target_feature(enable = "avx512f")]
#[inline]
fn cross(a: Cells, b: Cells) -> (__mmask16, __mmask16) {
    let p = _mm512_castps_si512(_mm512_mul_ps(a.cost, b.weight));
    let q = _mm512_castps_si512(_mm512_mul_ps(b.cost, a.weight));
    let diff = _mm512_sub_epi32(q, p);
    let bound = _mm512_set1_epi32(UNDECIDED_UP_TO);
    (
        _mm512_cmpgt_epi32_mask(diff, bound),
        _mm512_cmpgt_epu32_mask(diff, bound),
    )
}

#[target_feature(enable = "avx512f")]
#[inline]
fn blend(take: __mmask16, keep: Cells, new: Cells) -> Cells {
    Cells {
        cost: _mm512_mask_blend_ps(take, keep.cost, new.cost),
        weight: _mm512_mask_blend_ps(take, keep.weight, new.weight),
    }
}

#[cfg(test)]
mod tests {
    use super::super::decide::tests::{cross_rule, near_ties};
    use super::*;

    #[test]
    fn the_vector_rule_is_the_scalar_rule() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return;
        }
        for chunk in near_ties(200_000, 77).chunks_exact(W) {
            let column = |k: usize| {
                let v: [f32; W] = std::array::from_fn(|t| chunk[t][k]);
                // SAFETY: `v` holds W floats.
                unsafe { _mm512_loadu_ps(v.as_ptr()) }
            };
            let (a, b) = (
                Cells {
                    cost: column(0),
                    weight: column(1),
                },
                Cells {
                    cost: column(2),
                    weight: column(3),
                },
            );
            // SAFETY: the CPU has AVX-512F (checked above).
            let (less, decided) = unsafe { cross(a, b) };
            for (t, &[a, la, b, lb]) in chunk.iter().enumerate() {
                let got = (decided >> t & 1 == 1).then_some(less >> t & 1 == 1);
                assert_eq!(got, cross_rule(a, la, b, lb), "{a} / {la} < {b} / {lb}");
            }
        }
    }
}
