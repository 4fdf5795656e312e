//! The AVX-512F sweep: 16 reference frames per vector, several session frames per
//! pass over the reference.
//!
//! A pass computes the columns of [`PASS`] consecutive session frames block by
//! block: for a block of 16 reference frames, column i, then i + 1 (which reads
//! column i's block and the previous block's last lanes, both still in registers).
//! Only the pass's last two columns go to memory, so the working arrays (larger than
//! L1 for a 20 s reference) are streamed once per pass instead of once per session
//! frame. With many dimensions the local costs of a whole [`group`] are computed
//! first, as a small matrix product; with few, inside the pass.

use std::arch::x86_64::*;

use super::{FRONT, Workspace};

const W: usize = super::MAX_LANES;

/// Session frames per call. With many dimensions their local costs are computed
/// first, as one small matrix product over the reference (which is then read once
/// per group rather than once per pass), then their columns in passes of [`PASS`]
/// frames; with few, one pass computes both.
pub(super) fn group(dims: usize) -> usize {
    if dims <= FUSED_DIMS {
        PASS
    } else {
        TILE_FRAMES
    }
}

/// Session frames whose local costs are computed together, by two blocks of
/// reference frames at a time: 16 independent chains of multiply-adds, each
/// reference vector loaded once for eight of them (fewer frames read the reference
/// from L2 more often, more run out of registers; measured).
const TILE_FRAMES: usize = 8;

/// Up to this many dimensions the local costs are cheap, and are computed inside
/// the recurrence's loop instead of ahead of it (faster there, measured: storing and
/// reloading them costs more than they do).
const FUSED_DIMS: usize = 3;

/// Session frames whose columns share one pass over the reference: each pass reads
/// the previous column's block in registers, and two keep the chain through a
/// block's columns short (measured against four).
const PASS: usize = 2;

/// Columns of the session frames given by `queries` (one per entry of `ends`), the
/// first of them session frame `frame`; see the module doc.
#[target_feature(enable = "avx512f")]
pub(super) fn sweep(ws: &mut Workspace, queries: &[f32], ends: &mut [(f32, f32)], frame: usize) {
    let frames = ends.len();
    let fused = ws.dims <= FUSED_DIMS;
    let shape = if fused {
        frames <= PASS
    } else {
        frames == TILE_FRAMES || frames == 1
    };
    if !ws.fits(queries, ends, frames, 0) || !shape {
        return;
    }
    // Instances for the common dimensions keep the frames' values in registers.
    if fused {
        return match (frames, ws.dims) {
            (1, 1) => sweep_n::<1, 1>(ws, queries, 0, ends, frame),
            (1, 2) => sweep_n::<1, 2>(ws, queries, 0, ends, frame),
            (1, _) => sweep_n::<1, 3>(ws, queries, 0, ends, frame),
            (_, 1) => sweep_n::<PASS, 1>(ws, queries, 0, ends, frame),
            (_, 2) => sweep_n::<PASS, 2>(ws, queries, 0, ends, frame),
            (_, _) => sweep_n::<PASS, 3>(ws, queries, 0, ends, frame),
        };
    }
    local_cost_tile(ws, queries, frames);
    let pass = frames.min(PASS);
    for (first, ends) in ends.chunks_exact_mut(pass).enumerate() {
        let first = first * pass;
        if first > 0 {
            ws.advance(pass, frame + first - 1);
        }
        if pass == 1 {
            sweep_n::<1, 0>(ws, queries, first, ends, frame + first);
        } else {
            sweep_n::<PASS, 0>(ws, queries, first, ends, frame + first);
        }
    }
}

/// The local costs of the session frames given by `queries` (all the call's
/// frames, [`TILE_FRAMES`] or one) against every reference frame, into `ws.tile`
/// (frame f's row at [`tile_row`]): the scalar kernel's `squared_distances`, lane by
/// lane.
#[target_feature(enable = "avx512f")]
fn local_cost_tile(ws: &mut Workspace, queries: &[f32], frames: usize) {
    ws.tile
        .grow_to(frames * tile_row_len(ws.stride), f32::INFINITY);
    if frames == TILE_FRAMES {
        tile_rows::<TILE_FRAMES, 2>(ws, queries);
    } else {
        tile_rows::<1, 4>(ws, queries);
    }
}

/// Where row `f` of the tile starts: rows of `stride` local costs, each after a
/// line of infinite padding (reference frames before 0), so that the block of
/// left neighbours of a row's first block loads like any other.
fn tile_row(stride: usize, f: usize) -> usize {
    f * tile_row_len(stride) + FRONT
}

fn tile_row_len(stride: usize) -> usize {
    FRONT + stride
}

/// [`local_cost_tile`] for `F` frames, `B` blocks of reference frames at a time and
/// single blocks for the rest.
#[target_feature(enable = "avx512f")]
fn tile_rows<const F: usize, const B: usize>(ws: &mut Workspace, queries: &[f32]) {
    let blocks = ws.stride / W;
    let mut b = 0;
    while b + B <= blocks {
        tile_block::<F, B>(ws, queries, b);
        b += B;
    }
    while b < blocks {
        tile_block::<F, 1>(ws, queries, b);
        b += 1;
    }
}

/// The local costs of the call's `F` session frames against `B` blocks of reference
/// frames from block `b0`, into the tile.
#[target_feature(enable = "avx512f")]
#[inline]
fn tile_block<const F: usize, const B: usize>(ws: &mut Workspace, queries: &[f32], b0: usize) {
    let stride = ws.stride;
    if queries.len() != F * (ws.dims + 1) || ws.tile.len() < F * tile_row_len(stride) {
        return;
    }
    // SAFETY: `queries` holds the F frames' queries and the tile F rows (checked
    // above), and the callers keep b0 + B within the blocks.
    unsafe {
        let sums = local_costs::<F, 0, B>(&ws.reference, &ws.norms, ws.dims, queries, b0);
        for (b, sums) in sums.iter().enumerate() {
            for (f, &sum) in sums.iter().enumerate() {
                let at = tile_row(stride, f) + (b0 + b) * W;
                _mm512_storeu_ps(ws.tile.as_mut_ptr().add(at), sum);
            }
        }
    }
}

/// The local costs of the call's `F` session frames (given by `queries`, as
/// `write_queries` makes them) against `B` blocks of reference frames from block
/// `b0`: the scalar kernel's `squared_distances`, lane by lane. `D` is the
/// dimension count if fixed at compile time, 0 otherwise.
///
/// # Safety
/// `queries` holds F x (dims + 1) values, and the blocks `b0..b0 + B` are within the
/// workspace's `reference` and `norms`.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn local_costs<const F: usize, const D: usize, const B: usize>(
    reference: &[f32],
    norms: &[f32],
    dims: usize,
    queries: &[f32],
    b0: usize,
) -> [[__m512; F]; B] {
    let dims = if D == 0 { dims } else { D };
    // SAFETY (every access below): as the caller promises. Unchecked, so that the
    // broadcasts are hoisted (fixed dimensions) or loaded once per dimension.
    unsafe {
        // (`write_queries` puts value k of frame f at k * F + f.)
        let query = |f: usize, k: usize| _mm512_set1_ps(*queries.get_unchecked(k * F + f));
        let ref_at = |b: usize, k: usize| {
            _mm512_loadu_ps(
                reference
                    .as_ptr()
                    .add(Workspace::block_offset(dims, b0 + b, k)),
            )
        };
        // Plain loops rather than `array::from_fn` and `map`, whose closures are not
        // inlined into this function's target features.
        let mut sums = [[_mm512_setzero_ps(); F]; B];
        for (b, sums) in sums.iter_mut().enumerate() {
            let norms = _mm512_loadu_ps(norms.as_ptr().add((b0 + b) * W));
            for (f, sum) in sums.iter_mut().enumerate() {
                *sum = _mm512_add_ps(norms, query(f, 0));
            }
        }
        let mut q = [_mm512_setzero_ps(); F];
        for k in 0..dims {
            for (f, q) in q.iter_mut().enumerate() {
                *q = query(f, k + 1);
            }
            for (b, sums) in sums.iter_mut().enumerate() {
                let r = ref_at(b, k);
                for (sum, &q) in sums.iter_mut().zip(&q) {
                    *sum = _mm512_fmadd_ps(r, q, *sum);
                }
            }
        }
        // max(0, x) is the scalar `clamp_cancellation`: 0 where 0 > x, else x (NaN
        // kept).
        // (Nested loops: through `flatten` the compiler kept the sums in memory.)
        for sums in sums.iter_mut() {
            for sum in sums.iter_mut() {
                *sum = _mm512_max_ps(_mm512_setzero_ps(), *sum);
            }
        }
        sums
    }
}

/// One column's block, or a cell's candidates: costs and starts.
#[derive(Clone, Copy)]
struct Cells {
    cost: __m512,
    start: __m512,
}

/// The columns of `F` session frames (1 or 2), the call's frames `first..`, the
/// first of them session frame `frame`. With
/// `D` = 0 their local costs are in the tile; otherwise `D` is the dimension count
/// and they are computed here, block by block (computing them a block ahead, or
/// into the tile, measured slower at D = 3).
#[target_feature(enable = "avx512f")]
#[inline(never)]
fn sweep_n<const F: usize, const D: usize>(
    ws: &mut Workspace,
    queries: &[f32],
    first: usize,
    ends: &mut [(f32, f32)],
    frame: usize,
) {
    const { assert!(F == 1 || F == 2) };
    let Workspace {
        m,
        dims,
        stride,
        reference,
        norms,
        tile,
        prev,
        prev2,
        last,
        last2,
        ..
    } = ws;
    let (m, dims, stride) = (*m, *dims, *stride);
    // Fused: the call's only pass (first = 0).
    let locals_given = if D == 0 {
        tile.len() >= (first + F) * tile_row_len(stride)
    } else {
        D == dims && first == 0 && queries.len() == F * (dims + 1)
    };
    if ends.len() != F || !locals_given {
        return;
    }
    // SAFETY: checked just above (the queries for the frames, the blocks within
    // the workspace).
    let fused = |b: usize| unsafe { local_costs::<F, D, 1>(reference, norms, dims, queries, b)[0] };
    // Whole blocks up to the last reference frame; lanes past it are never read.
    let blocks = m.div_ceil(W);
    let end_block = (m - 1) / W;
    let end_lane = (m - 1) % W;
    let lanes_past_end = (blocks * W - m) as u32;
    let two = _mm512_set1_ps(2.0);
    let inf = _mm512_set1_ps(f32::INFINITY);

    // The block before block 0 as seen by each column of the group: its last two
    // lanes are the padding frames -2 and -1, a free start at the next session
    // frame (cost 0) after the unreachable frame -2.
    let pad_block = |f: usize| Cells {
        cost: _mm512_mask_mov_ps(inf, 1 << 15, _mm512_setzero_ps()),
        start: _mm512_set1_ps((frame + f + 1) as f32),
    };
    let mut before: [Cells; F] = std::array::from_fn(pad_block);
    // The local costs of the block before, for each column (padding is infinite).
    let mut locals_before = [inf; F];

    for b in 0..blocks {
        let j0 = b * W;
        let x0 = j0 + FRONT;
        let care: __mmask16 = if b + 1 == blocks {
            u16::MAX >> lanes_past_end
        } else {
            u16::MAX
        };
        // SAFETY (every load and store below): `Workspace::new` made each column
        // array FRONT + stride long, so x0 - 2 >= 0 and x0 + W <= FRONT + stride, and
        // with D = 0 the tile holds rows up to first + F, each after its padding
        // line (checked above), so j0 - 1 within a row is still in the tile.
        unsafe {
            let locals: [__m512; F] = if D == 0 {
                std::array::from_fn(|f| {
                    _mm512_loadu_ps(tile.as_ptr().add(tile_row(stride, first + f) + j0))
                })
            } else {
                fused(b)
            };
            // Column i0 - 1 at x - 1 and x - 2, column i0 - 2 at x - 1, local cost
            // of column i0 - 1 at x.
            let load = |v: &[f32], back: usize| _mm512_loadu_ps(v.as_ptr().add(x0 - back));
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
                        local_up = locals[f - 1];
                    }
                    let d = locals[f];
                    // From the tile where it is there (a load instead of a shuffle,
                    // whose port the recurrence is short of).
                    let local_left = if D == 0 {
                        _mm512_loadu_ps(tile.as_ptr().add(tile_row(stride, first + f) + j0 - 1))
                    } else {
                        _mm512_castsi512_ps(_mm512_alignr_epi32::<15>(
                            _mm512_castps_si512(d),
                            _mm512_castps_si512(locals_before[f]),
                        ))
                    };
                    // c + 2 d in one rounding, as the scalar's c + 2.0 * d (doubling is
                    // exact).
                    let plus_twice = |c: __m512, d: __m512| _mm512_fmadd_ps(two, d, c);
                    let diag = Cells {
                        cost: plus_twice(up_left.cost, d),
                        start: up_left.start,
                    };
                    let long_session = Cells {
                        cost: _mm512_add_ps(plus_twice(up2_left.cost, local_up), d),
                        start: up2_left.start,
                    };
                    let long_reference = Cells {
                        cost: _mm512_add_ps(plus_twice(up_left2.cost, local_left), d),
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
            let store = |v: &mut [f32], x: __m512| _mm512_storeu_ps(v.as_mut_ptr().add(x0), x);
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
        start: s(cur.start, before.start),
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

/// The scalar kernel's choice (`kernel::choose_step`) in every lane, decided as
/// [`super::decide`] says. `weight_base` + t - start is lane t's path weight.
#[target_feature(enable = "avx512f")]
#[inline]
fn choose(
    diag: Cells,
    long_session: Cells,
    long_reference: Cells,
    care: __mmask16,
    weight_base: f32,
) -> Cells {
    let same_start = _mm512_mask_cmpeq_ps_mask(
        _mm512_cmpeq_ps_mask(diag.start, long_session.start),
        diag.start,
        long_reference.start,
    );
    if same_start & care == care {
        // Equal weights: the smallest cost, diag's where they tie (all the same path
        // weight and start).
        let best = _mm512_min_ps(long_session.cost, diag.cost);
        return Cells {
            cost: _mm512_min_ps(long_reference.cost, best),
            start: diag.start,
        };
    }
    // The starts differ: by rounded cross products, or exactly where two products
    // are equal.
    let lanes = _mm512_setr_ps(
        0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
    );
    let base = _mm512_add_ps(lanes, _mm512_set1_ps(weight_base));
    let weighed = |c: Cells| Weighed {
        cost: c.cost,
        start: c.start,
        weight: _mm512_sub_ps(base, c.start),
    };
    let (diag, long_session, long_reference) = (
        weighed(diag),
        weighed(long_session),
        weighed(long_reference),
    );
    let (less, open) = cross(long_session, diag, care);
    let best = blend(less, diag, long_session);
    let (less2, open2) = cross(long_reference, best, care);
    if open | open2 == 0 {
        return blend(less2, best, long_reference).cells();
    }
    choose_exactly(diag, long_session, long_reference)
}

/// A candidate with its path weights.
#[derive(Clone, Copy)]
struct Weighed {
    cost: __m512,
    start: __m512,
    weight: __m512,
}

impl Weighed {
    fn cells(self) -> Cells {
        Cells {
            cost: self.cost,
            start: self.start,
        }
    }
}

/// Lanes where `a` is less than `b` by normalised cost as far as the rounded cross
/// products tell, and the lanes of `care` where they are equal and tell nothing.
#[target_feature(enable = "avx512f")]
#[inline]
fn cross(a: Weighed, b: Weighed, care: __mmask16) -> (__mmask16, __mmask16) {
    let p = _mm512_mul_ps(a.cost, b.weight);
    let q = _mm512_mul_ps(b.cost, a.weight);
    (
        _mm512_cmp_ps_mask::<_CMP_LT_OQ>(p, q),
        _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(care, p, q),
    )
}

/// [`choose`] by the scalar's rule in every lane, in f64. (Inlined although rare:
/// out of line, its arguments went through the stack in every block that reached
/// the cross products, which cost about 7 % at D = 3, measured.)
#[target_feature(enable = "avx512f")]
#[inline]
fn choose_exactly(diag: Weighed, long_session: Weighed, long_reference: Weighed) -> Cells {
    let best = blend(exact_less(long_session, diag), diag, long_session);
    blend(exact_less(long_reference, best), best, long_reference).cells()
}

/// `kernel::normalised_less(a, la, b, lb)` in every lane: the costs and weights
/// widened to f64 (exactly), the products exact, compared.
#[target_feature(enable = "avx512f")]
#[inline]
fn exact_less(a: Weighed, b: Weighed) -> __mmask16 {
    let low = |v: __m512| _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    let high = |v: __m512| {
        _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(
            _mm512_castps_pd(v),
        )))
    };
    let less = |a_cost, a_weight, b_cost, b_weight| {
        _mm512_cmp_pd_mask::<_CMP_LT_OQ>(
            _mm512_mul_pd(a_cost, b_weight),
            _mm512_mul_pd(b_cost, a_weight),
        )
    };
    let less_low = less(low(a.cost), low(a.weight), low(b.cost), low(b.weight));
    let less_high = less(high(a.cost), high(a.weight), high(b.cost), high(b.weight));
    __mmask16::from(less_low) | __mmask16::from(less_high) << 8
}

#[target_feature(enable = "avx512f")]
#[inline]
fn blend(take: __mmask16, keep: Weighed, new: Weighed) -> Weighed {
    Weighed {
        cost: _mm512_mask_blend_ps(take, keep.cost, new.cost),
        start: _mm512_mask_blend_ps(take, keep.start, new.start),
        weight: _mm512_mask_blend_ps(take, keep.weight, new.weight),
    }
}

#[cfg(test)]
mod tests {
    use super::super::decide::tests::{cross_rule, exact_rule, near_ties};
    use super::*;

    #[test]
    fn the_vector_tests_are_the_scalar_rule() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return;
        }
        for chunk in near_ties(200_000, 77).chunks_exact(W) {
            let column = |k: usize| {
                let v: [f32; W] = std::array::from_fn(|t| chunk[t][k]);
                // SAFETY: `v` holds W floats.
                unsafe { _mm512_loadu_ps(v.as_ptr()) }
            };
            // SAFETY (the intrinsics): the CPU has AVX-512F (checked above).
            let zero = unsafe { _mm512_setzero_ps() };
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
            let ((less, open), exact) = unsafe { (cross(a, b, u16::MAX), exact_less(a, b)) };
            for (t, &[a, la, b, lb]) in chunk.iter().enumerate() {
                let got = (open >> t & 1 == 0).then_some(less >> t & 1 == 1);
                assert_eq!(got, cross_rule(a, la, b, lb), "{a} / {la} < {b} / {lb}");
                assert_eq!(exact >> t & 1 == 1, exact_rule(a, la, b, lb));
            }
        }
    }
}
