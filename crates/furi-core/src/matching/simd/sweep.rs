//! The sweep, written once over [`Lanes`]: the columns of one or two session
//! frames per pass over the reference, block by block of `W` reference frames.
//! For a block, column i, then i + 1 (which reads column i's block and the previous
//! block's last lanes, both still in registers); only the pass's last two columns
//! go to memory, so the working arrays (larger than L1 for a 20 s reference) are
//! streamed once per pass instead of once per session frame. With few dimensions
//! the local costs are computed inside the pass; with many (where the instruction
//! set says, [`Lanes::FUSED_DIMS`]) those of a group of [`TILE_FRAMES`] are computed
//! first, as one small matrix product over the reference (read then once per group
//! rather than once per pass).
//!
//! # How a cell's step is chosen
//!
//! The scalar kernel keeps the candidate of lowest normalised cost,
//! [`normalised_less`](crate::matching::kernel::normalised_less): `a / la < b / lb`
//! for costs a, b and positive integer path weights la, lb, exactly. [`choose`]
//! decides it block by block:
//!
//! 1. **The same start.** The three candidates of a cell whose paths start at the
//!    same session frame have the same weight, and the exact comparison is `a < b`.
//!    Then the choice is a minimum, [`Lanes::min`] being the rule's "replace if
//!    less". Most blocks of cells are such, once the paths into a stretch of the
//!    reference have merged (measured: 68 % to 85 % of all the blocks of 16 cells on
//!    the benchmark's walks, 74 % on the features of the 3-minute workload that
//!    `furi bench-workload` writes).
//! 2. **Rounded cross products.** Otherwise take `P = fl(a lb)` and `Q = fl(b la)`,
//!    each rounded once to f32. Rounding is monotonic, so `a lb >= b la` gives
//!    `P >= Q`: hence `P < Q` proves "less", and likewise `P > Q` proves "not less".
//!    If either is NaN, so is a cost, and the rule's answer is "not less", as the
//!    compare's. This holds for every value (overflow to infinity, underflow and
//!    zeros included), as long as the weights are exact integers in f32, which
//!    `vector_paths_apply` guarantees.
//! 3. **Equal products.** Where `P == Q` the rounding may have hidden the order;
//!    those blocks are decided by the rule itself, in f64, lane by lane in vector
//!    form ([`Lanes::exact_less`]): an f32 converts to f64 exactly and the products
//!    are exact there, so the answer is the scalar's bit for bit.

use super::lanes::Lanes;
use super::{FRONT, MAX_LANES, Workspace};

/// Session frames whose local costs are computed together ahead of their passes,
/// by two blocks of reference frames at a time: 16 independent chains of
/// multiply-adds, each reference vector loaded once for eight of them (fewer frames
/// read the reference from L2 more often, more run out of registers; measured on
/// AVX-512).
const TILE_FRAMES: usize = 8;

/// Session frames per call of [`sweep`] for `dims` dimensions.
pub(super) fn group<I: Lanes>(dims: usize) -> usize {
    if dims > I::FUSED_DIMS {
        TILE_FRAMES
    } else {
        I::PASS
    }
}

/// Columns of the session frames given by `queries` (one per entry of `ends`,
/// [`group`] of them or one), the first of them session frame `frame`.
pub(super) fn sweep<I: Lanes>(
    isa: I,
    ws: &mut Workspace,
    queries: &[f32],
    ends: &mut [(f32, f32)],
    frame: usize,
) {
    // The caller's `advance` after a tiled group takes its last two columns from
    // the last pass, so a set that tiles makes passes of two.
    const { assert!(I::PASS == 2 || (I::PASS == 1 && I::FUSED_DIMS == usize::MAX)) };
    let frames = ends.len();
    let fused = ws.dims <= I::FUSED_DIMS;
    let shape = if fused {
        frames <= I::PASS
    } else {
        frames == TILE_FRAMES || frames == 1
    };
    if !ws.fits(queries, ends, frames) || !shape {
        return;
    }
    // Instances for the common dimensions keep the frames' values in registers.
    if fused {
        return match (frames, ws.dims) {
            (1, 1) => isa.columns::<1, 1, false>(ws, queries, 0, ends, frame),
            (1, 2) => isa.columns::<1, 2, false>(ws, queries, 0, ends, frame),
            (1, 3) => isa.columns::<1, 3, false>(ws, queries, 0, ends, frame),
            (1, _) => isa.columns::<1, 0, false>(ws, queries, 0, ends, frame),
            (_, 1) => isa.columns::<2, 1, false>(ws, queries, 0, ends, frame),
            (_, 2) => isa.columns::<2, 2, false>(ws, queries, 0, ends, frame),
            (_, 3) => isa.columns::<2, 3, false>(ws, queries, 0, ends, frame),
            (_, _) => isa.columns::<2, 0, false>(ws, queries, 0, ends, frame),
        };
    }
    if frames == TILE_FRAMES {
        isa.tile::<TILE_FRAMES, 2>(ws, queries);
    } else {
        isa.tile::<1, 4>(ws, queries);
    }
    let pass = frames.min(I::PASS);
    for (first, ends) in ends.chunks_exact_mut(pass).enumerate() {
        let first = first * pass;
        if first > 0 {
            ws.advance(pass, frame + first - 1);
        }
        if pass == 1 {
            isa.columns::<1, 0, true>(ws, queries, first, ends, frame + first);
        } else {
            isa.columns::<2, 0, true>(ws, queries, first, ends, frame + first);
        }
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

/// The local costs of the `F` session frames given by `queries` against every
/// reference frame, into `ws.tile` (frame f's row at [`tile_row`]), `B` blocks of
/// reference frames at a time and single blocks for the rest.
#[inline(always)]
pub(super) fn tile_rows<I: Lanes, const F: usize, const B: usize>(
    isa: I,
    ws: &mut Workspace,
    queries: &[f32],
) {
    ws.tile.grow_to(F * tile_row_len(ws.stride), f32::INFINITY);
    if queries.len() != F * (ws.dims + 1)
        || !reference_fits::<I>(ws, ws.stride)
        || ws.tile.len() < F * tile_row_len(ws.stride)
    {
        return;
    }
    let blocks = ws.stride / I::W;
    let mut b = 0;
    while b + B <= blocks {
        // SAFETY: the blocks b.. b + B are below `blocks`, which fill the stride,
        // and the reference and the tile were checked above.
        unsafe { tile_block::<I, F, B>(isa, ws, queries, b) };
        b += B;
    }
    while b < blocks {
        // SAFETY: as above, for block b.
        unsafe { tile_block::<I, F, 1>(isa, ws, queries, b) };
        b += 1;
    }
}

/// Whether the workspace's norms and reference hold every block of `W` reference
/// frames up to `frames` ([`reference_at`]'s loads for each dimension), `frames`
/// being at most the stride; the condition of [`local_costs`].
#[inline(always)]
fn reference_fits<I: Lanes>(ws: &Workspace, frames: usize) -> bool {
    const { assert!(MAX_LANES.is_multiple_of(I::W)) };
    frames <= ws.stride
        && ws.stride.is_multiple_of(MAX_LANES)
        && ws.norms.len() >= ws.stride
        && ws
            .dims
            .checked_mul(ws.stride)
            .is_some_and(|len| ws.reference.len() >= len)
}

/// [`tile_rows`] for the `B` blocks from block `b0`.
///
/// # Safety
///
/// [`reference_fits`] for `(b0 + B) W` frames, and the tile holds `F` rows.
#[inline(always)]
unsafe fn tile_block<I: Lanes, const F: usize, const B: usize>(
    isa: I,
    ws: &mut Workspace,
    queries: &[f32],
    b0: usize,
) {
    let stride = ws.stride;
    // SAFETY: the caller's promise is this one's.
    let sums =
        unsafe { local_costs::<I, F, 0, B>(isa, &ws.reference, &ws.norms, ws.dims, queries, b0) };
    for (b, sums) in sums.iter().enumerate() {
        for (f, &sum) in sums.iter().enumerate() {
            // SAFETY: row f ends at (f + 1) x `tile_row_len(stride)`, within the F
            // rows the caller promised, and the block ends at most at the stride.
            unsafe {
                isa.store_unchecked(&mut ws.tile, tile_row(stride, f) + (b0 + b) * I::W, sum)
            };
        }
    }
}

/// Where the values of dimension k for the block of `W` reference frames from
/// frame `block * W` are in the workspace's reference (written without the
/// division and remainder of `Workspace::offset` where a block is a whole line).
#[inline(always)]
fn reference_at<I: Lanes>(dims: usize, block: usize, k: usize) -> usize {
    if I::W == MAX_LANES {
        Workspace::block_offset(dims, block, k)
    } else {
        Workspace::offset(dims, block * I::W, k)
    }
}

/// The local costs of `F` session frames (given by `queries`, as `write_queries`
/// makes them) against `B` blocks of reference frames from block `b0`: the scalar
/// kernel's `squared_distances`, lane by lane. `D` is the dimension count if fixed
/// at compile time, 0 otherwise. Plain loops rather than `array::from_fn` and `map`,
/// whose closures are not inlined into the entry points' target features.
///
/// # Safety
///
/// `reference` and `norms` are the workspace's (of `dims` dimensions, `D` being 0
/// or `dims`) and [`reference_fits`] holds for `(b0 + B) W` frames: the loads are
/// unchecked.
#[inline(always)]
unsafe fn local_costs<I: Lanes, const F: usize, const D: usize, const B: usize>(
    isa: I,
    reference: &[f32],
    norms: &[f32],
    dims: usize,
    queries: &[f32],
    b0: usize,
) -> [[I::V; F]; B] {
    let dims = if D == 0 { dims } else { D };
    let zero = isa.splat(0.0);
    let mut sums = [[zero; F]; B];
    // (`write_queries` puts value k of frame f at k * F + f, the norms first. Their
    // length is checked once, before the loop over the dimensions, so that its trip
    // count is one the compiler knows: a constant for fixed dimensions, which
    // unrolls it, and `dims` otherwise, which it unrolls by two. Through
    // `take(dims)` every step tested two ends and the loop was not unrolled: 3 to 5 %
    // slower at D = 42, measured on AVX2.)
    let Some((frame_norms, minus_twice)) = queries.split_at_checked(F) else {
        return sums;
    };
    let Some(minus_twice) = minus_twice.get(..dims * F) else {
        return sums;
    };
    for (b, sums) in sums.iter_mut().enumerate() {
        // SAFETY: block b0 + b ends at most at `(b0 + B) W` <= the stride <= the
        // norms' length, as the caller promised.
        let norms = unsafe { isa.load_unchecked(norms, (b0 + b) * I::W) };
        for (sum, &q) in sums.iter_mut().zip(frame_norms) {
            *sum = isa.add(norms, isa.splat(q));
        }
    }
    let mut q = [zero; F];
    for (k, values) in minus_twice.chunks_exact(F).enumerate() {
        for (q, &v) in q.iter_mut().zip(values) {
            *q = isa.splat(v);
        }
        for (b, sums) in sums.iter_mut().enumerate() {
            // SAFETY: k < dims, and the block's line of MAX_LANES frames (W dividing
            // MAX_LANES) is within the stride, so that the W values end at most at
            // dims x stride, within the reference as the caller promised.
            let r = unsafe { isa.load_unchecked(reference, reference_at::<I>(dims, b0 + b, k)) };
            for (sum, &q) in sums.iter_mut().zip(&q) {
                *sum = isa.mul_add(r, q, *sum);
            }
        }
    }
    // (Nested loops: through `flatten` the compiler kept the sums in memory.)
    for sums in sums.iter_mut() {
        for sum in sums.iter_mut() {
            *sum = isa.clamp_cancellation(*sum);
        }
    }
    sums
}

/// One column's block, or a cell's candidates: costs and starts (the first session
/// frame of the path, an exact integer).
#[derive(Clone, Copy)]
struct Cells<V> {
    cost: V,
    start: V,
}

/// The columns of `F` session frames (1 or 2), the call's frames `first..`, the
/// first of them session frame `frame`. With `TILED` their local costs are in the
/// tile; otherwise they are computed here, block by block (computing them a block
/// ahead, or into the tile, measured slower at D = 3), `D` being the dimension count
/// if fixed, 0 for any.
#[inline(always)]
pub(super) fn columns<I: Lanes, const F: usize, const D: usize, const TILED: bool>(
    isa: I,
    ws: &mut Workspace,
    queries: &[f32],
    first: usize,
    ends: &mut [(f32, f32)],
    frame: usize,
) {
    const { assert!(F == 1 || F == 2) };
    // The bounds of every load and store of the loop below, checked once for the
    // call: the column arrays hold FRONT + stride floats (`Workspace::new`), and the
    // blocks (up to the last reference frame) end within the stride.
    let column_len = FRONT + ws.stride;
    let in_bounds = [
        &ws.prev.cost,
        &ws.prev.start,
        &ws.prev.local,
        &ws.prev2.cost,
        &ws.prev2.start,
        &ws.last.cost,
        &ws.last.start,
        &ws.last.local,
        &ws.last2.cost,
        &ws.last2.start,
    ]
    .iter()
    .all(|column| column.len() >= column_len)
        && (ws.m.div_ceil(I::W).checked_mul(I::W)).is_some_and(|end| reference_fits::<I>(ws, end));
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
    } = ws;
    let (m, dims, stride) = (*m, *dims, *stride);
    let locals_given = if TILED {
        tile.len() >= (first + F) * tile_row_len(stride)
    } else {
        (D == 0 || D == dims) && first == 0 && queries.len() == F * (dims + 1)
    };
    if m == 0 || ends.len() != F || !locals_given || !in_bounds {
        return;
    }
    // Plain slices, so that their lengths and addresses stay in registers across
    // the stores.
    let (reference, norms, tile): (&[f32], &[f32], &[f32]) = (reference, norms, tile);
    let (prev_cost, prev_start, prev_local): (&[f32], &[f32], &[f32]) =
        (&prev.cost, &prev.start, &prev.local);
    let (prev2_cost, prev2_start): (&[f32], &[f32]) = (&prev2.cost, &prev2.start);
    let (last_cost, last_start, last_local): (&mut [f32], &mut [f32], &mut [f32]) =
        (&mut last.cost, &mut last.start, &mut last.local);
    let (last2_cost, last2_start): (&mut [f32], &mut [f32]) = (&mut last2.cost, &mut last2.start);

    let w = I::W;
    // Whole blocks up to the last reference frame; lanes past it are never read.
    let blocks = m.div_ceil(w);
    let end_lane = (m - 1) % w;
    let all = u32::MAX >> (32 - w);
    let care_in_last = all >> (blocks * w - m);
    let (zero, two, inf) = (isa.splat(0.0), isa.splat(2.0), isa.splat(f32::INFINITY));

    // The block before block 0 as seen by each column of the group: its last two
    // lanes are the padding frames -2 and -1, a free start at the next session
    // frame (cost 0) after the unreachable frame -2.
    let last_lane = isa.eq(isa.lane_numbers(), isa.splat((w - 1) as f32));
    let mut before = [Cells {
        cost: isa.select(last_lane, inf, zero),
        start: zero,
    }; F];
    for (f, cells) in before.iter_mut().enumerate() {
        cells.start = isa.splat((frame + f + 1) as f32);
    }
    // The local costs of the block before, for each column (padding is infinite).
    let mut locals_before = [inf; F];

    for b in 0..blocks {
        let j0 = b * w;
        let x0 = j0 + FRONT;
        let care = if b + 1 == blocks { care_in_last } else { all };
        let mut locals = [inf; F];
        if TILED {
            for (f, local) in locals.iter_mut().enumerate() {
                // SAFETY: row first + f ends at (first + f + 1) x
                // `tile_row_len(stride)`, within the tile (`locals_given`), and the
                // block within the row's stride (`in_bounds`).
                *local = unsafe { isa.load_unchecked(tile, tile_row(stride, first + f) + j0) };
            }
        } else {
            // (Interleaving the frames' chains of dependent multiply-adds hides
            // their latency.)
            // SAFETY: the workspace's reference and norms, which hold the blocks up
            // to `blocks` (`in_bounds`); D is 0 or `dims` (`locals_given`).
            let [fused] =
                unsafe { local_costs::<I, F, D, 1>(isa, reference, norms, dims, queries, b) };
            locals = fused;
        }
        // Column i0 - 1 at x - 1 and x - 2, column i0 - 2 at x - 1, local cost of
        // column i0 - 1 at x.
        // SAFETY: for the five loads, x0 - 2 >= FRONT - 2 >= 0 and x0 + W <= FRONT +
        // blocks x W <= FRONT + stride, within the columns (`in_bounds`).
        let (mut up_left, mut up_left2, mut up2_left, mut local_up) = unsafe {
            (
                Cells {
                    cost: isa.load_unchecked(prev_cost, x0 - 1),
                    start: isa.load_unchecked(prev_start, x0 - 1),
                },
                Cells {
                    cost: isa.load_unchecked(prev_cost, x0 - 2),
                    start: isa.load_unchecked(prev_start, x0 - 2),
                },
                Cells {
                    cost: isa.load_unchecked(prev2_cost, x0 - 1),
                    start: isa.load_unchecked(prev2_start, x0 - 1),
                },
                isa.load_unchecked(prev_local, x0),
            )
        };
        let mut cells = before;
        // One column of the group; a macro so that `f` is a constant and the
        // arrays above stay in registers.
        macro_rules! column {
            ($f:literal) => {{
                let f: usize = $f;
                if f > 0 {
                    // The previous column of the group, moved up one and two lanes.
                    up2_left = up_left;
                    up_left = Cells {
                        cost: isa.shift1(cells[f - 1].cost, before[f - 1].cost),
                        start: isa.shift1(cells[f - 1].start, before[f - 1].start),
                    };
                    up_left2 = Cells {
                        cost: isa.shift2(cells[f - 1].cost, before[f - 1].cost),
                        start: isa.shift2(cells[f - 1].start, before[f - 1].start),
                    };
                    local_up = locals[f - 1];
                }
                let d = locals[f];
                // From the tile where it is there (a load instead of a shuffle,
                // whose port the recurrence is short of).
                let local_left = if TILED {
                    // SAFETY: as the block's load above, one frame lower, where
                    // the row's line of padding is.
                    unsafe { isa.load_unchecked(tile, tile_row(stride, first + f) + j0 - 1) }
                } else {
                    isa.shift1(d, locals_before[f])
                };
                // c + 2 d in one rounding, as the scalar's c + 2.0 * d (doubling is
                // exact).
                let diag = Cells {
                    cost: isa.mul_add(two, d, up_left.cost),
                    start: up_left.start,
                };
                let long_session = Cells {
                    cost: isa.add(isa.mul_add(two, local_up, up2_left.cost), d),
                    start: up2_left.start,
                };
                let long_reference = Cells {
                    cost: isa.add(isa.mul_add(two, local_left, up_left2.cost), d),
                    start: up_left2.start,
                };
                // Path weights (i + 1) - s + (j + 1) at lane t: (i + j0 + 2 + t) - s.
                let weight_base = (frame + f + j0 + 2) as f32;
                cells[f] = choose(isa, diag, long_session, long_reference, care, weight_base);
            }};
        }
        column!(0);
        if F > 1 {
            column!(1);
        }
        before = cells;
        locals_before = locals;
        let (c_last, c_last2) = (cells[F - 1], cells[F.saturating_sub(2)]);
        // SAFETY: for the stores, x0 + W <= FRONT + stride, as for the loads.
        unsafe {
            isa.store_unchecked(last_cost, x0, c_last.cost);
            isa.store_unchecked(last_start, x0, c_last.start);
            isa.store_unchecked(last_local, x0, locals[F - 1]);
            if F > 1 {
                isa.store_unchecked(last2_cost, x0, c_last2.cost);
                isa.store_unchecked(last2_start, x0, c_last2.start);
            }
        }
    }
    // Each column's end, its cell of the last reference frame, from the last
    // block's cells (there is one, m > 0) after the loop rather than by a test of
    // the block inside it: that test and the lane stores it guarded made the loop
    // spill more registers, and cost 5 to 10 % at D = 3 on AVX2 (measured).
    for (end, cells) in ends.iter_mut().zip(&before) {
        *end = (
            lane(isa, cells.cost, end_lane),
            lane(isa, cells.start, end_lane),
        );
    }
}

/// Lane `i` of `v`.
#[inline(always)]
fn lane<I: Lanes>(isa: I, v: I::V, i: usize) -> f32 {
    let mut out = [0.0f32; MAX_LANES];
    isa.store(&mut out, 0, v);
    out.get(i).copied().unwrap_or(f32::INFINITY)
}

/// The scalar kernel's choice (`kernel::choose_step`) in every lane of `care`,
/// decided as the module doc says. `weight_base` + t - start is lane t's path
/// weight.
#[inline(always)]
fn choose<I: Lanes>(
    isa: I,
    diag: Cells<I::V>,
    long_session: Cells<I::V>,
    long_reference: Cells<I::V>,
    care: u32,
    weight_base: f32,
) -> Cells<I::V> {
    let same_start = isa.and(
        isa.eq(diag.start, long_session.start),
        isa.eq(diag.start, long_reference.start),
    );
    if isa.bits(same_start) & care == care {
        // Equal weights: the smallest cost, diag's where they tie (all the same path
        // weight and start).
        let best = isa.min(long_session.cost, diag.cost);
        return Cells {
            cost: isa.min(long_reference.cost, best),
            start: diag.start,
        };
    }
    // The starts differ: by rounded cross products, or exactly where two products
    // are equal.
    let base = isa.add(isa.lane_numbers(), isa.splat(weight_base));
    let (diag, long_session, long_reference) = (
        weighed(isa, base, diag),
        weighed(isa, base, long_session),
        weighed(isa, base, long_reference),
    );
    let (less, open) = cross(isa, long_session, diag);
    let best = blend(isa, less, diag, long_session);
    let (less2, open2) = cross(isa, long_reference, best);
    if isa.bits(isa.or(open, open2)) & care == 0 {
        return blend(isa, less2, best, long_reference).cells();
    }
    // (Inlined although rare: out of line, its arguments went through the stack in
    // every block that reached the cross products, which cost about 7 % at D = 3,
    // measured.)
    let best = blend(isa, exact_less(isa, long_session, diag), diag, long_session);
    blend(
        isa,
        exact_less(isa, long_reference, best),
        best,
        long_reference,
    )
    .cells()
}

/// A candidate with its path weights.
#[derive(Clone, Copy)]
struct Weighed<V> {
    cost: V,
    start: V,
    weight: V,
}

/// `c` with its path weights, `base` - start.
#[inline(always)]
fn weighed<I: Lanes>(isa: I, base: I::V, c: Cells<I::V>) -> Weighed<I::V> {
    Weighed {
        cost: c.cost,
        start: c.start,
        weight: isa.sub(base, c.start),
    }
}

impl<V> Weighed<V> {
    #[inline(always)]
    fn cells(self) -> Cells<V> {
        Cells {
            cost: self.cost,
            start: self.start,
        }
    }
}

/// Lanes where `a` is less than `b` by normalised cost as far as the rounded cross
/// products tell, and lanes where they are equal and tell nothing.
#[inline(always)]
fn cross<I: Lanes>(isa: I, a: Weighed<I::V>, b: Weighed<I::V>) -> (I::Mask, I::Mask) {
    let p = isa.mul(a.cost, b.weight);
    let q = isa.mul(b.cost, a.weight);
    (isa.lt(p, q), isa.eq(p, q))
}

#[inline(always)]
fn exact_less<I: Lanes>(isa: I, a: Weighed<I::V>, b: Weighed<I::V>) -> I::Mask {
    isa.exact_less(a.cost, a.weight, b.cost, b.weight)
}

#[inline(always)]
fn blend<I: Lanes>(
    isa: I,
    take: I::Mask,
    keep: Weighed<I::V>,
    new: Weighed<I::V>,
) -> Weighed<I::V> {
    Weighed {
        cost: isa.select(take, keep.cost, new.cost),
        start: isa.select(take, keep.start, new.start),
        weight: isa.select(take, keep.weight, new.weight),
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::portable::Portable;
    use super::super::run_lanes;
    use super::*;
    use crate::matching::kernel::{self, Reference, Series, normalised_less};

    /// The cross-product test in scalar form: `Some(a / la < b / lb)` where it
    /// decides.
    fn cross_rule(a: f32, la: f32, b: f32, lb: f32) -> Option<bool> {
        let (p, q) = (a * lb, b * la);
        if p == q { None } else { Some(p < q) }
    }

    /// The rule itself, for tests taking weights as f32.
    fn exact_rule(a: f32, la: f32, b: f32, lb: f32) -> bool {
        normalised_less(a, f64::from(la), b, f64::from(lb))
    }

    /// xorshift64: a small deterministic generator, so failures reproduce.
    fn generator(mut seed: u64) -> impl FnMut() -> u64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        }
    }

    /// Near-ties, the hard cases: both quotients within a few ulps of one value q,
    /// plus zeros, infinities and NaN, against integer weights below 2^17 (equal
    /// ones among them).
    fn near_ties(count: usize, seed: u64) -> Vec<[f32; 4]> {
        let mut next = generator(seed);
        (0..count)
            .map(|_| {
                let (r, r2) = (next(), next());
                let la = (2 + r % 100_000) as f32;
                let lb = if r2 >> 56 & 7 == 0 {
                    la
                } else {
                    (2 + (r >> 20) % 100_000) as f32
                };
                let q = f32::from_bits(0x3000_0000 + (r2 as u32 % 0x1000_0000));
                let near = |l: f32, bits: u64| {
                    f32::from_bits(
                        (q * l)
                            .to_bits()
                            .wrapping_add(bits as u32 % 5)
                            .wrapping_sub(2),
                    )
                };
                let (mut a, mut b) = (near(la, r >> 40), near(lb, r >> 44));
                match r2 >> 60 {
                    0 => a = 0.0,
                    1 => b = 0.0,
                    2 => a = f32::INFINITY,
                    3 => b = f32::INFINITY,
                    4 => (a, b) = (f32::INFINITY, f32::INFINITY),
                    5 => a = f32::NAN,
                    6 => b = a,
                    _ => {}
                }
                [a, la, b, lb]
            })
            .collect()
    }

    #[test]
    fn the_cross_product_test_agrees_with_the_rule_wherever_it_decides() {
        let mut open = 0;
        for [a, la, b, lb] in near_ties(3_000_000, 0x1234_5678_9abc_def0) {
            let less = exact_rule(a, la, b, lb);
            match cross_rule(a, la, b, lb) {
                Some(test) => assert_eq!(test, less, "{a} / {la} < {b} / {lb}"),
                None => open += 1,
            }
            if a == f32::INFINITY || a.is_nan() {
                assert!(!less, "an infinite or missing candidate is never less");
            }
        }
        // These are all near-ties; on real costs equal products are rare.
        assert!(open < 1_500_000, "{open} open");
    }

    #[test]
    fn with_equal_weights_the_rule_compares_costs() {
        for [a, la, b, _] in near_ties(1_000_000, 99) {
            assert_eq!(exact_rule(a, la, b, la), a < b, "{a} / {la} < {b} / {la}");
        }
    }

    #[test]
    fn the_rule_is_exact_where_rounded_quotients_tie() {
        // Two neighbouring floats whose thirds round to the same f32.
        let (a, b) = (0..1000)
            .map(|k| f32::from_bits(1.9f32.to_bits() + k))
            .map(|a| (a, f32::from_bits(a.to_bits() + 1)))
            .find(|(a, b)| a / 3.0 == b / 3.0)
            .expect("a pair whose quotients tie");
        assert!(exact_rule(a, 3.0, b, 3.0));
        assert!(!exact_rule(b, 3.0, a, 3.0));
        // 2/4 and 3/6 are the same real number: neither is less.
        assert!(!exact_rule(2.0, 4.0, 3.0, 6.0) && !exact_rule(3.0, 6.0, 2.0, 4.0));
    }

    /// `isa`'s cross products and exact comparison, lane by lane, against the rule on
    /// near-ties.
    pub(in super::super) fn the_lanes_decide_as_the_scalar_rule<I: Lanes>(isa: I, seed: u64) {
        let zero = isa.splat(0.0);
        for chunk in near_ties(200_000, seed).chunks_exact(I::W) {
            let column = |k: usize| {
                let values: Vec<f32> = chunk.iter().map(|c| c[k]).collect();
                isa.load(&values, 0)
            };
            let weighed = |cost, weight| Weighed {
                cost,
                start: zero,
                weight,
            };
            let (a, b) = (weighed(column(0), column(1)), weighed(column(2), column(3)));
            let (less, open) = cross(isa, a, b);
            let (less, open) = (isa.bits(less), isa.bits(open));
            let exact = isa.bits(exact_less(isa, a, b));
            for (t, &[a, la, b, lb]) in chunk.iter().enumerate() {
                let got = (open >> t & 1 == 0).then_some(less >> t & 1 == 1);
                assert_eq!(got, cross_rule(a, la, b, lb), "{a} / {la} < {b} / {lb}");
                assert_eq!(exact >> t & 1 == 1, exact_rule(a, la, b, lb));
            }
        }
    }

    #[test]
    fn the_portable_lanes_decide_as_the_scalar_rule() {
        the_lanes_decide_as_the_scalar_rule(Portable::<4, 2, 0>, 76);
        the_lanes_decide_as_the_scalar_rule(Portable::<8, 2, 0>, 78);
        the_lanes_decide_as_the_scalar_rule(Portable::<16, 2, 0>, 77);
    }

    /// A series of `frames` x `dims`: a random walk, or small integers (many tied
    /// costs and equal cross products, left to the exact comparison).
    fn series(next: &mut impl FnMut() -> u64, ties: bool, frames: usize, dims: usize) -> Vec<f32> {
        let mut at = vec![0.0f32; dims];
        (0..frames * dims)
            .map(|k| {
                let r = next();
                let p = &mut at[k % dims];
                *p = if ties {
                    (r % 3) as f32
                } else {
                    *p + (r >> 40) as f32 / (1u64 << 24) as f32 - 0.5
                };
                *p
            })
            .collect()
    }

    /// The sweep over `isa` against the scalar kernel, bit for bit, on lengths that
    /// leave remainders in every width and group.
    fn the_sweep_matches_the_scalar_kernel<I: Lanes>(isa: I, shape: &str) {
        let mut next = generator(0x5eed ^ I::W as u64);
        for (m, dims) in [
            (1, 1),
            (3, 2),
            (8, 3),
            (15, 4),
            (16, 7),
            (17, 3),
            (33, 30),
            (100, 2),
        ] {
            for n in [1, 2, m, m + 9, 3 * m + 5] {
                for ties in [false, true] {
                    let reference = series(&mut next, ties, m, dims);
                    let session = series(&mut next, ties, n, dims);
                    let r = Reference::new(Series::new(&reference, dims));
                    let s = Series::new(&session, dims);
                    let expected = kernel::subsequence_scalar(&r, s);
                    let got = run_lanes(isa, &r, s);
                    assert_eq!(got.len(), expected.len());
                    for (i, (x, y)) in got.iter().zip(&expected).enumerate() {
                        assert!(
                            x.cost.to_bits() == y.cost.to_bits() && x.start == y.start,
                            "{shape}, M = {m}, N = {n}, D = {dims}, ties {ties}, frame {i}: \
                             {x:?} against {y:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_sweep_in_every_shape_matches_the_scalar_kernel() {
        the_sweep_matches_the_scalar_kernel(Portable::<16, 2, 3>, "AVX-512's");
        the_sweep_matches_the_scalar_kernel(Portable::<8, 2, { usize::MAX }>, "AVX2's");
        the_sweep_matches_the_scalar_kernel(Portable::<4, 1, { usize::MAX }>, "NEON's");
        // Local costs always ahead of the passes, at any width.
        the_sweep_matches_the_scalar_kernel(Portable::<16, 2, 0>, "16 lanes, tiled");
        the_sweep_matches_the_scalar_kernel(Portable::<8, 2, 0>, "8 lanes, tiled");
        the_sweep_matches_the_scalar_kernel(Portable::<4, 2, 0>, "4 lanes, tiled");
    }
}
