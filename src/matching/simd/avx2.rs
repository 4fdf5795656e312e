//! The AVX2 sweep: 8 reference frames per vector, two session frames per pass over
//! the reference. The same computation as [`super::avx512`] (see there and
//! [`super::decide`]) with vector masks instead of mask registers; two frames per
//! pass because AVX2 has half the registers.

use std::arch::x86_64::*;

use super::decide::UNDECIDED_UP_TO;
use super::{FRONT, Workspace};

const W: usize = 8;

/// Session frames per pass.
pub(super) const GROUP: usize = 2;

/// Columns of the session frames given by `queries` (one per entry of `ends`). With
/// `fast`, comparisons are decided without dividing where [`super::decide`] allows
/// it (the caller has checked the data).
#[target_feature(enable = "avx2,fma")]
pub(super) fn sweep(ws: &mut Workspace, queries: &[f32], ends: &mut [(f32, f32)], fast: bool) {
    macro_rules! dispatch {
        ($f:literal) => {
            match (ws.dims, fast) {
                (1, true) => sweep_n::<$f, 1, true>(ws, queries, ends),
                (2, true) => sweep_n::<$f, 2, true>(ws, queries, ends),
                (3, true) => sweep_n::<$f, 3, true>(ws, queries, ends),
                (_, true) => sweep_n::<$f, 0, true>(ws, queries, ends),
                (1, false) => sweep_n::<$f, 1, false>(ws, queries, ends),
                (2, false) => sweep_n::<$f, 2, false>(ws, queries, ends),
                (3, false) => sweep_n::<$f, 3, false>(ws, queries, ends),
                (_, false) => sweep_n::<$f, 0, false>(ws, queries, ends),
            }
        };
    }
    if ends.len() == GROUP {
        dispatch!(2)
    } else {
        dispatch!(1)
    }
}

/// One column's block: its costs and onward weights (path weight + 2,
/// `ColumnState::onward`).
///
/// Also a candidate for a cell, whose `weight` is then one short of the candidate's
/// path weight (diag's onward weight less one, the long steps' onward weight as it
/// is), as [`choose`] and [`cross`] take them.
#[derive(Clone, Copy)]
struct Cells {
    cost: __m256,
    weight: __m256,
}

/// `F` session frames per pass (1 or 2); `D` the dimensions if fixed, 0 for any.
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn sweep_n<const F: usize, const D: usize, const FAST: bool>(
    ws: &mut Workspace,
    queries: &[f32],
    ends: &mut [(f32, f32)],
) {
    const { assert!(F == 1 || F == 2) };
    if !ws.fits(queries, ends, F, D) {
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
        last2,
        ..
    } = ws;
    let (m, dims) = (*m, *dims);
    // Whole blocks up to the last reference frame; lanes past it are never read.
    let blocks = m.div_ceil(W);
    let end_block = (m - 1) / W;
    let end_lane = (m - 1) % W;
    let lanes_past_end = blocks * W - m;
    let one = _mm256_set1_ps(1.0);
    let two = _mm256_set1_ps(2.0);
    let three = _mm256_set1_ps(3.0);
    let inf = _mm256_set1_ps(f32::INFINITY);

    // The block before block 0: the padding frames -2 and -1 in its last two lanes,
    // a free start (cost 0, weight 0, onward 2) after the unreachable frame -2.
    let pad_block = Cells {
        cost: _mm256_blend_ps::<0b1000_0000>(inf, _mm256_setzero_ps()),
        weight: two,
    };
    let mut before = [pad_block; F];
    let mut locals_before = [inf; F];

    for b in 0..blocks {
        let j0 = b * W;
        let x0 = j0 + FRONT;
        let care: i32 = if b + 1 == blocks {
            0xff >> lanes_past_end
        } else {
            0xff
        };
        // SAFETY (every load and store below): `Workspace::new` made each column
        // array FRONT + stride long, the norms stride long and the reference
        // dims x stride, so x0 - 2 >= 0, x0 + W <= FRONT + stride, j0 + W <= stride and,
        // W dividing the reference's blocks, `Workspace::offset(dims, j0, k)` + W
        // <= dims x stride.
        unsafe {
            let ref_at =
                |k: usize| _mm256_loadu_ps(reference.as_ptr().add(Workspace::offset(dims, j0, k)));
            // The group's local costs, dimension by dimension for both columns at once
            // (interleaving the two chains of dependent multiply-adds hides their latency).
            let norms_at = _mm256_loadu_ps(norms.as_ptr().add(j0));
            let locals = local_costs::<F, D>(ref_at, norms_at, queries, dims);
            let load = |v: &[f32], back: usize| _mm256_loadu_ps(v.as_ptr().add(x0 - back));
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
            let mut local_up = load(&prev.local, 0);
            let mut cells = [pad_block; F];
            macro_rules! column {
                ($f:expr) => {{
                    let f: usize = $f;
                    if f > 0 {
                        up2_left = up_left;
                        up_left = shift::<1>(cells[f - 1], before[f - 1]);
                        up_left2 = shift::<2>(cells[f - 1], before[f - 1]);
                        local_up = locals[f - 1];
                    }
                    let d = locals[f];
                    let local_left = shift_one(d, locals_before[f]);
                    // c + 2 d in one rounding, as the scalar's c + 2.0 * d (doubling is
                    // exact).
                    let plus_twice = |c: __m256, d: __m256| _mm256_fmadd_ps(two, d, c);
                    // Every candidate's weight one short (see `Cells`): the onward
                    // weight w + 2 less one for diag (w + 2), as it is for the others
                    // (w + 3).
                    let diag = Cells {
                        cost: plus_twice(up_left.cost, d),
                        weight: _mm256_sub_ps(up_left.weight, one),
                    };
                    let long_session = Cells {
                        cost: _mm256_add_ps(plus_twice(up2_left.cost, local_up), d),
                        weight: up2_left.weight,
                    };
                    let long_reference = Cells {
                        cost: _mm256_add_ps(plus_twice(up_left2.cost, local_left), d),
                        weight: up_left2.weight,
                    };
                    let best = choose::<FAST>(diag, long_session, long_reference, care);
                    if b == end_block {
                        ends[f] = (lane(best.cost, end_lane), lane(best.weight, end_lane) + 1.0);
                    }
                    // (Onward: the chosen weight + 2.)
                    cells[f] = Cells {
                        cost: best.cost,
                        weight: _mm256_add_ps(best.weight, three),
                    };
                }};
            }
            column!(0);
            if F > 1 {
                column!(1);
            }
            before = cells;
            locals_before = locals;
            let store = |v: &mut [f32], x: __m256| _mm256_storeu_ps(v.as_mut_ptr().add(x0), x);
            let (c_last, c_last2) = (cells[F - 1], cells[F.saturating_sub(2)]);
            store(&mut last.cost, c_last.cost);
            store(&mut last.onward, c_last.weight);
            store(&mut last.local, locals[F - 1]);
            if F > 1 {
                store(&mut last2.cost, c_last2.cost);
                store(&mut last2.onward, c_last2.weight);
            }
        }
    }
}

/// Squared distances of the block's reference frames to each of the `F` session
/// frames, from their squared norms and the frames' queries (`queries`, as
/// `write_queries` makes them): the scalar kernel's `squared_distances`, lane by
/// lane. `D` is the dimension count if fixed at compile time, 0 otherwise.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn local_costs<const F: usize, const D: usize>(
    ref_at: impl Fn(usize) -> __m256,
    norms: __m256,
    queries: &[f32],
    dims: usize,
) -> [__m256; F] {
    let dims = if D == 0 { dims } else { D };
    // SAFETY: `Workspace::fits` checked that `queries` holds F x (dims + 1) values.
    // Unchecked, so that the broadcasts are hoisted out of the sweep's loop (fixed
    // dimensions) or read straight from memory by the multiply-adds.
    // (`write_queries` puts value k of frame f at k * F + f.)
    let query = |f: usize, k: usize| _mm256_set1_ps(unsafe { *queries.get_unchecked(k * F + f) });
    // Plain loops rather than `array::from_fn` and `map`, as on the AVX-512 path.
    let mut sums = [_mm256_setzero_ps(); F];
    for (f, sum) in sums.iter_mut().enumerate() {
        *sum = _mm256_add_ps(norms, query(f, 0));
    }
    for k in 0..dims {
        let r = ref_at(k);
        for (f, sum) in sums.iter_mut().enumerate() {
            *sum = _mm256_fmadd_ps(r, query(f, k + 1), *sum);
        }
    }
    // max(0, x) is the scalar `clamp_cancellation`: 0 where 0 > x, else x (NaN kept).
    for sum in sums.iter_mut() {
        *sum = _mm256_max_ps(_mm256_setzero_ps(), *sum);
    }
    sums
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

/// `cur` moved up one lane, lane 0 taken from `before`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn shift_one(cur: __m256, before: __m256) -> __m256 {
    shift_by::<12>(cur, before)
}

/// `cur` moved up `BY` lanes (1 or 2), the lanes below 0 taken from `before`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn shift<const BY: usize>(cur: Cells, before: Cells) -> Cells {
    if BY == 1 {
        Cells {
            cost: shift_by::<12>(cur.cost, before.cost),
            weight: shift_by::<12>(cur.weight, before.weight),
        }
    } else {
        Cells {
            cost: shift_by::<8>(cur.cost, before.cost),
            weight: shift_by::<8>(cur.weight, before.weight),
        }
    }
}

/// Lane `i` of `v`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn lane(v: __m256, i: usize) -> f32 {
    let mut out = [0.0f32; W];
    // SAFETY: `out` holds W floats.
    unsafe { _mm256_storeu_ps(out.as_mut_ptr(), v) };
    out.get(i).copied().unwrap_or(f32::INFINITY)
}

/// The scalar kernel's choice: diag, replaced by long session if its normalised
/// cost is lower, replaced by long reference if lower still (strict `<`). Weights
/// in and out are one short, as [`Cells`] says.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn choose<const FAST: bool>(
    diag: Cells,
    long_session: Cells,
    long_reference: Cells,
    care: i32,
) -> Cells {
    if FAST {
        let (less, decided) = cross(long_session, diag);
        let best = blend(less, diag, long_session);
        let (less2, decided2) = cross(long_reference, best);
        if _mm256_movemask_ps(_mm256_and_ps(decided, decided2)) & care == care {
            return blend(less2, best, long_reference);
        }
        // An infinite candidate is never less, which settles unreachable cells (two
        // infinite candidates, diff = 0); the rule already gives "not less" for an
        // infinite candidate against a finite one, so `less` needs no change.
        let infinite =
            |c: Cells| _mm256_cmp_ps::<_CMP_EQ_OQ>(c.cost, _mm256_set1_ps(f32::INFINITY));
        let settled = _mm256_and_ps(
            _mm256_or_ps(decided, infinite(long_session)),
            _mm256_or_ps(decided2, infinite(long_reference)),
        );
        if _mm256_movemask_ps(settled) & care == care {
            return blend(less2, best, long_reference);
        }
    }
    let norm = |c: Cells| _mm256_div_ps(c.cost, _mm256_add_ps(c.weight, _mm256_set1_ps(1.0)));
    let diag_norm = norm(diag);
    let session_norm = norm(long_session);
    let less = _mm256_cmp_ps::<_CMP_LT_OQ>(session_norm, diag_norm);
    let best = blend(less, diag, long_session);
    let best_norm = _mm256_blendv_ps(diag_norm, session_norm, less);
    let less2 = _mm256_cmp_ps::<_CMP_LT_OQ>(norm(long_reference), best_norm);
    blend(less2, best, long_reference)
}

/// Lanes (all bits set) where `a` is surely less than `b` by normalised cost, and
/// lanes where the cross-product rule of [`super::decide`] settles it either way.
/// The weights are one short (see [`Cells`]): the product with the own weight is
/// the multiply-add `c w + c`, which rounds the exact `c (w + 1)` once, as a
/// multiplication by the integer w + 1 would.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn cross(a: Cells, b: Cells) -> (__m256, __m256) {
    let p = _mm256_castps_si256(_mm256_fmadd_ps(a.cost, b.weight, a.cost));
    let q = _mm256_castps_si256(_mm256_fmadd_ps(b.cost, a.weight, b.cost));
    let diff = _mm256_sub_epi32(q, p);
    let less = _mm256_cmpgt_epi32(diff, _mm256_set1_epi32(UNDECIDED_UP_TO));
    // Unsigned diff > UNDECIDED_UP_TO: negative differences are decided too.
    let above = _mm256_set1_epi32(UNDECIDED_UP_TO + 1);
    let decided = _mm256_cmpeq_epi32(_mm256_max_epu32(diff, above), diff);
    (_mm256_castsi256_ps(less), _mm256_castsi256_ps(decided))
}

#[target_feature(enable = "avx2,fma")]
#[inline]
fn blend(take: __m256, keep: Cells, new: Cells) -> Cells {
    Cells {
        cost: _mm256_blendv_ps(keep.cost, new.cost, take),
        weight: _mm256_blendv_ps(keep.weight, new.weight, take),
    }
}

#[cfg(test)]
mod tests {
    use super::super::decide::tests::{cross_rule, near_ties};
    use super::*;

    #[test]
    fn the_vector_rule_is_the_scalar_rule() {
        if !super::super::KernelPath::Avx2.is_available() {
            return;
        }
        for chunk in near_ties(200_000, 78).chunks_exact(W) {
            let column = |k: usize| {
                let v: [f32; W] = std::array::from_fn(|t| chunk[t][k]);
                // SAFETY: `v` holds W floats.
                unsafe { _mm256_loadu_ps(v.as_ptr()) }
            };
            // (Weights are given one short.)
            // SAFETY: the CPU has AVX2 and FMA (checked above).
            let short = |v: __m256| unsafe { _mm256_sub_ps(v, _mm256_set1_ps(1.0)) };
            let (a, b) = (
                Cells {
                    cost: column(0),
                    weight: short(column(1)),
                },
                Cells {
                    cost: column(2),
                    weight: short(column(3)),
                },
            );
            // SAFETY: as above.
            let (less, decided) = unsafe { cross(a, b) };
            // SAFETY: as above.
            let (less, decided) =
                unsafe { (_mm256_movemask_ps(less), _mm256_movemask_ps(decided)) };
            for (t, &[a, la, b, lb]) in chunk.iter().enumerate() {
                let got = (decided >> t & 1 == 1).then_some(less >> t & 1 == 1);
                assert_eq!(got, cross_rule(a, la, b, lb), "{a} / {la} < {b} / {lb}");
            }
        }
    }
}
