//! The AVX2 sweep: 8 reference frames per vector, two session frames per pass over
//! the reference. The same computation as [`super::avx512`] (see there and
//! [`super::decide`]) with vector masks instead of mask registers.

use std::arch::x86_64::*;

use super::{FRONT, Workspace};

const W: usize = 8;

/// Session frames per pass.
pub(super) const GROUP: usize = 2;

/// Columns of the session frames given by `queries` (one per entry of `ends`), the
/// first of them session frame `frame`.
#[target_feature(enable = "avx2,fma")]
pub(super) fn sweep(ws: &mut Workspace, queries: &[f32], ends: &mut [(f32, f32)], frame: usize) {
    macro_rules! dispatch {
        ($f:literal) => {
            match ws.dims {
                1 => sweep_n::<$f, 1>(ws, queries, ends, frame),
                2 => sweep_n::<$f, 2>(ws, queries, ends, frame),
                3 => sweep_n::<$f, 3>(ws, queries, ends, frame),
                _ => sweep_n::<$f, 0>(ws, queries, ends, frame),
            }
        };
    }
    if ends.len() == GROUP {
        dispatch!(2)
    } else {
        dispatch!(1)
    }
}

/// One column's block, or a cell's candidates: costs and starts.
#[derive(Clone, Copy)]
struct Cells {
    cost: __m256,
    start: __m256,
}

/// `F` session frames per pass (1 or 2); `D` the dimensions if fixed, 0 for any.
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
fn sweep_n<const F: usize, const D: usize>(
    ws: &mut Workspace,
    queries: &[f32],
    ends: &mut [(f32, f32)],
    frame: usize,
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
    let two = _mm256_set1_ps(2.0);
    let inf = _mm256_set1_ps(f32::INFINITY);

    // The block before block 0 as seen by each column of the group: the padding
    // frames -2 and -1 in its last two lanes, a free start at the next session frame
    // (cost 0) after the unreachable frame -2.
    let pad_block = |f: usize| Cells {
        cost: _mm256_blend_ps::<0b1000_0000>(inf, _mm256_setzero_ps()),
        start: _mm256_set1_ps((frame + f + 1) as f32),
    };
    let mut before: [Cells; F] = std::array::from_fn(pad_block);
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
                start: load(&prev.start, 1),
            };
            let mut up_left2 = Cells {
                cost: load(&prev.cost, 2),
                start: load(&prev.start, 2),
            };
            let mut up2_left = Cells {
                cost: load(&prev2.cost, 1),
                start: load(&prev2.start, 1),
            };
            let mut local_up = load(&prev.local, 0);
            let mut cells = before;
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
                    let diag = Cells {
                        cost: plus_twice(up_left.cost, d),
                        start: up_left.start,
                    };
                    let long_session = Cells {
                        cost: _mm256_add_ps(plus_twice(up2_left.cost, local_up), d),
                        start: up2_left.start,
                    };
                    let long_reference = Cells {
                        cost: _mm256_add_ps(plus_twice(up_left2.cost, local_left), d),
                        start: up_left2.start,
                    };
                    // Path weights (i + 1) - s + (j + 1) at lane t: (i + j0 + 2 + t) - s.
                    let weight_base = (frame + f + j0 + 2) as f32;
                    cells[f] = choose(diag, long_session, long_reference, care, weight_base);
                    if b == end_block {
                        let (cost, start) = (cells[f].cost, cells[f].start);
                        ends[f] = (lane(cost, end_lane), lane(start, end_lane));
                    }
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
            store(&mut last.start, c_last.start);
            store(&mut last.local, locals[F - 1]);
            if F > 1 {
                store(&mut last2.cost, c_last2.cost);
                store(&mut last2.start, c_last2.start);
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
            start: shift_by::<12>(cur.start, before.start),
        }
    } else {
        Cells {
            cost: shift_by::<8>(cur.cost, before.cost),
            start: shift_by::<8>(cur.start, before.start),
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

/// The scalar kernel's choice (`kernel::choose_step`) in every lane, decided as
/// [`super::decide`] says. `weight_base` + t - start is lane t's path weight.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn choose(
    diag: Cells,
    long_session: Cells,
    long_reference: Cells,
    care: i32,
    weight_base: f32,
) -> Cells {
    let same_start = _mm256_and_ps(
        _mm256_cmp_ps::<_CMP_EQ_OQ>(diag.start, long_session.start),
        _mm256_cmp_ps::<_CMP_EQ_OQ>(diag.start, long_reference.start),
    );
    if _mm256_movemask_ps(same_start) & care == care {
        // Equal weights: the smallest cost, diag's where they tie (all the same path
        // weight and start).
        let best = _mm256_min_ps(long_session.cost, diag.cost);
        return Cells {
            cost: _mm256_min_ps(long_reference.cost, best),
            start: diag.start,
        };
    }
    // The starts differ: by rounded cross products, or exactly where two products
    // are equal.
    let lanes = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
    let base = _mm256_add_ps(lanes, _mm256_set1_ps(weight_base));
    let weighed = |c: Cells| Weighed {
        cost: c.cost,
        start: c.start,
        weight: _mm256_sub_ps(base, c.start),
    };
    let (diag, long_session, long_reference) = (
        weighed(diag),
        weighed(long_session),
        weighed(long_reference),
    );
    let (less, open) = cross(long_session, diag);
    let best = blend(less, diag, long_session);
    let (less2, open2) = cross(long_reference, best);
    if _mm256_movemask_ps(_mm256_or_ps(open, open2)) & care == 0 {
        return blend(less2, best, long_reference).cells();
    }
    choose_exactly(diag, long_session, long_reference)
}

/// A candidate with its path weights.
#[derive(Clone, Copy)]
struct Weighed {
    cost: __m256,
    start: __m256,
    weight: __m256,
}

impl Weighed {
    fn cells(self) -> Cells {
        Cells {
            cost: self.cost,
            start: self.start,
        }
    }
}

/// Lanes (all bits set) where `a` is less than `b` by normalised cost as far as the
/// rounded cross products tell, and lanes where they are equal and tell nothing.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn cross(a: Weighed, b: Weighed) -> (__m256, __m256) {
    let p = _mm256_mul_ps(a.cost, b.weight);
    let q = _mm256_mul_ps(b.cost, a.weight);
    (
        _mm256_cmp_ps::<_CMP_LT_OQ>(p, q),
        _mm256_cmp_ps::<_CMP_EQ_OQ>(p, q),
    )
}

/// [`choose`] by the scalar's rule in every lane, in f64. (Inlined although rare:
/// out of line, its arguments went through the stack in every block that reached
/// the cross products, which cost about 7 % at D = 3, measured.)
#[target_feature(enable = "avx2,fma")]
#[inline]
fn choose_exactly(diag: Weighed, long_session: Weighed, long_reference: Weighed) -> Cells {
    let best = blend(exact_less(long_session, diag), diag, long_session);
    blend(exact_less(long_reference, best), best, long_reference).cells()
}

/// `kernel::normalised_less(a, la, b, lb)` in every lane (all bits set): the costs
/// and weights widened to f64 (exactly), the products exact, compared.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn exact_less(a: Weighed, b: Weighed) -> __m256 {
    let low = |v: __m256| _mm256_cvtps_pd(_mm256_castps256_ps128(v));
    let high = |v: __m256| _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v));
    let less = |a_cost, a_weight, b_cost, b_weight| {
        _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(
            _mm256_mul_pd(a_cost, b_weight),
            _mm256_mul_pd(b_cost, a_weight),
        ))
    };
    let less_low = less(low(a.cost), low(a.weight), low(b.cost), low(b.weight));
    let less_high = less(high(a.cost), high(a.weight), high(b.cost), high(b.weight));
    // The eight lane bits back to a lane mask.
    let bits = _mm256_set1_epi32(less_low | less_high << 4);
    let lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    _mm256_castsi256_ps(_mm256_cmpeq_epi32(
        _mm256_and_si256(bits, lane_bit),
        lane_bit,
    ))
}

#[target_feature(enable = "avx2,fma")]
#[inline]
fn blend(take: __m256, keep: Weighed, new: Weighed) -> Weighed {
    Weighed {
        cost: _mm256_blendv_ps(keep.cost, new.cost, take),
        start: _mm256_blendv_ps(keep.start, new.start, take),
        weight: _mm256_blendv_ps(keep.weight, new.weight, take),
    }
}

#[cfg(test)]
mod tests {
    use super::super::decide::tests::{cross_rule, exact_rule, near_ties};
    use super::*;

    #[test]
    fn the_vector_tests_are_the_scalar_rule() {
        if !super::super::KernelPath::Avx2.is_available() {
            return;
        }
        for chunk in near_ties(200_000, 78).chunks_exact(W) {
            let column = |k: usize| {
                let v: [f32; W] = std::array::from_fn(|t| chunk[t][k]);
                // SAFETY: `v` holds W floats.
                unsafe { _mm256_loadu_ps(v.as_ptr()) }
            };
            // SAFETY (the intrinsics): the CPU has AVX2 and FMA (checked above).
            let zero = unsafe { _mm256_setzero_ps() };
            let (a, b) = (
                Weighed {
                    cost: column(0),
                    start: zero,
                    weight: column(1),
                },
                Weighed {
                    cost: column(2),
                    start: zero,
                    weight: column(3),
                },
            );
            // SAFETY: as above.
            let (less, open, exact) = unsafe {
                let (less, open) = cross(a, b);
                let exact = exact_less(a, b);
                (
                    _mm256_movemask_ps(less),
                    _mm256_movemask_ps(open),
                    _mm256_movemask_ps(exact),
                )
            };
            for (t, &[a, la, b, lb]) in chunk.iter().enumerate() {
                let got = (open >> t & 1 == 0).then_some(less >> t & 1 == 1);
                assert_eq!(got, cross_rule(a, la, b, lb), "{a} / {la} < {b} / {lb}");
                assert_eq!(exact >> t & 1 == 1, exact_rule(a, la, b, lb));
            }
        }
    }
}
