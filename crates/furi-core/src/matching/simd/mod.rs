//! Explicit SIMD versions of the subsequence kernel, chosen at run time.
//!
//! Written by hand because no crate does this sweep: it is the subsequence
//! recurrence with the start carried along and three candidates chosen by exactly
//! compared normalised costs, which has to agree with [`super::kernel`] to the bit,
//! and the compiler does not vectorise the scalar loop (each cell depends on its
//! neighbour in the same column through the choice). The sweep is written once
//! ([`sweep`]) over a small trait of vector operations ([`lanes::Lanes`]), which
//! each instruction set implements with its intrinsics, and which plain arrays
//! implement for the tests.
//!
//! Every cell of a column depends only on the two previous columns, so a column is
//! vectorised over the reference index j: lane t of a vector is reference frame
//! j0 + t. Local costs and recurrence are fused into one sweep over the reference,
//! except on the AVX-512 path with many dimensions, which computes a group's local
//! costs first as a small matrix product. Each path reproduces [`super::kernel`] to
//! the bit: the local cost starts from the same `|r|^2 + |s|^2` and adds
//! `r_k (-2 s_k)` for k = 0..D in order with fused multiply-adds (fused on every
//! path, so rounded once each, as the scalar `mul_add`), and the costs stored are
//! the same sums; the three-way choice between diag, long session and long
//! reference makes the scalar's exact comparisons, decided as the [`sweep`] module
//! says: by cost alone where the three candidates share their start (most blocks),
//! by rounded cross products where those provably agree, and in f64, as the scalar
//! does, where they do not.
//!
//! Working state differs from the scalar kernel's columns only in representation,
//! never in value: each cell keeps its start (an exact integer in f32) where the
//! scalar keeps its path weight, c + 2 d is one fused multiply-add (the same
//! rounding, doubling being exact), and the arrays are padded to whole vectors so
//! that no scalar remainder loop is needed (lanes past the reference's end compute
//! values that no real lane ever reads). Several session frames share one sweep
//! over the reference where the path supports it, so the working arrays are
//! streamed less often.

use std::sync::OnceLock;

use super::kernel::{self, EndMatch, Reference, Series};

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod lanes;
#[cfg(target_arch = "aarch64")]
mod neon;
#[cfg(test)]
mod portable;
mod sweep;

/// One implementation of the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelPath {
    Scalar,
    /// x86_64 AVX2 with FMA, 8 lanes.
    Avx2,
    /// x86_64 AVX-512F, 16 lanes.
    Avx512,
    /// aarch64 NEON (Advanced SIMD), 4 lanes.
    Neon,
}

impl KernelPath {
    pub fn name(self) -> &'static str {
        match self {
            KernelPath::Scalar => "scalar",
            KernelPath::Avx2 => "avx2",
            KernelPath::Avx512 => "avx512",
            KernelPath::Neon => "neon",
        }
    }

    /// Whether this CPU can run the path.
    pub(crate) fn is_available(self) -> bool {
        match self {
            KernelPath::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            // Advanced SIMD is part of the aarch64 baseline.
            #[cfg(target_arch = "aarch64")]
            KernelPath::Neon => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }
}

impl std::fmt::Display for KernelPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The paths this CPU can run, fastest last.
pub fn available_paths() -> Vec<KernelPath> {
    [
        KernelPath::Scalar,
        KernelPath::Neon,
        KernelPath::Avx2,
        KernelPath::Avx512,
    ]
    .into_iter()
    .filter(|p| p.is_available())
    .collect()
}

/// The fastest path this CPU can run, detected once.
pub fn best_path() -> KernelPath {
    static BEST: OnceLock<KernelPath> = OnceLock::new();
    *BEST.get_or_init(|| {
        available_paths()
            .last()
            .copied()
            .unwrap_or(KernelPath::Scalar)
    })
}

/// The kernel computed by `path`. A path this CPU cannot run, or a problem the
/// vector paths do not cover (mismatched dimensions, more than 2^24 frames), is
/// computed by the scalar path, which gives the same numbers.
pub fn subsequence_with(
    path: KernelPath,
    reference: &Reference,
    session: Series<'_>,
) -> Vec<EndMatch> {
    if !vector_paths_apply(reference, session) {
        return kernel::subsequence_scalar(reference, session);
    }
    let vector = match path {
        #[cfg(target_arch = "x86_64")]
        KernelPath::Avx512 => avx512::Avx512::new().map(|isa| run_lanes(isa, reference, session)),
        #[cfg(target_arch = "x86_64")]
        KernelPath::Avx2 => avx2::Avx2::new().map(|isa| run_lanes(isa, reference, session)),
        #[cfg(target_arch = "aarch64")]
        KernelPath::Neon => neon::Neon::new().map(|isa| run_lanes(isa, reference, session)),
        _ => None,
    };
    vector.unwrap_or_else(|| kernel::subsequence_scalar(reference, session))
}

/// The kernel by the sweep over `isa`'s lanes.
fn run_lanes<I: lanes::Lanes>(isa: I, reference: &Reference, session: Series<'_>) -> Vec<EndMatch> {
    let group = sweep::group::<I>(reference.dims);
    run(reference, session, group, |ws, queries, ends, i| {
        sweep::sweep(isa, ws, queries, ends, i)
    })
}

/// Whether the vector paths can compute this problem: matching non-empty shapes,
/// and every start and path weight `(i + 1) - s + (j + 1)` (padding lanes
/// included) an exact integer in f32, so that the weights the vector paths form
/// from the starts are the scalar's. A session longer than 38 hours at 120 Hz goes
/// to the scalar path.
fn vector_paths_apply(reference: &Reference, session: Series<'_>) -> bool {
    const EXACT: usize = 1 << 24;
    let (m, dims) = (reference.frames, reference.dims);
    m > 0
        && dims > 0
        && dims == session.dims
        && dims.checked_mul(m) == Some(reference.by_dim.len())
        && session.data.len().is_multiple_of(dims)
        && m.checked_add(session.frames())
            .is_some_and(|s| s < EXACT - 64)
}

/// The working columns of the vector paths, for one reference.
struct Workspace {
    m: usize,
    dims: usize,
    /// Reference frames rounded up to whole vectors of every width used.
    stride: usize,
    /// Block-major: the values of every dimension for 16 reference frames, then
    /// the next 16 (see [`Workspace::offset`]), zero past the reference's end,
    /// so that a block's local costs read one contiguous run of memory.
    reference: Lines,
    /// `norms[j]`, the reference frames' squared norms, zero past the end.
    norms: Lines,
    /// The two columns before the next session frame: index `j + FRONT` is
    /// reference frame j.
    prev: ColumnState,
    prev2: ColumnState,
    /// Where a sweep writes its last two columns.
    last: ColumnState,
    last2: ColumnState,
    /// Local costs computed ahead of the recurrence by the paths that do (one row
    /// per session frame of a sweep, laid out by the path).
    tile: Lines,
}

struct ColumnState {
    cost: Lines,
    /// The first session frame of the cell's path, an exact integer.
    start: Lines,
    /// The local cost.
    local: Lines,
}

impl ColumnState {
    fn new(len: usize) -> Self {
        ColumnState {
            cost: Lines::filled(len, f32::INFINITY),
            start: Lines::filled(len, 0.0),
            local: Lines::filled(len, f32::INFINITY),
        }
    }

    /// The padding entries, as the scalar's: reference frame -1 is a free start at
    /// session frame `start` (the frame after this column's), frame -2 is never
    /// reachable.
    fn set_free_start(&mut self, start: usize) {
        let (minus_two, minus_one) = (FRONT - 2, FRONT - 1);
        self.cost[minus_two] = f32::INFINITY;
        self.cost[minus_one] = 0.0;
        self.start[minus_one] = start as f32;
    }
}

/// Entries in front of reference frame 0 in the vector columns: index `j + FRONT`
/// is reference frame j, `FRONT - 1` the virtual frame -1 (a free start) and
/// `FRONT - 2` frame -2 (never reachable), as the scalar columns' padding. A whole
/// line of them, so that every block of cells a sweep stores starts a cache line:
/// a store that splits two lines costs about twice as much.
const FRONT: usize = MAX_LANES;

/// One cache line of floats.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Line([f32; MAX_LANES]);

/// A float array that starts on a cache line, as whole lines: vector loads and
/// stores at multiples of [`MAX_LANES`] never split two lines.
struct Lines(Vec<Line>);

impl Lines {
    /// At least `len` floats, all `value`.
    fn filled(len: usize, value: f32) -> Self {
        Lines(vec![Line([value; MAX_LANES]); len.div_ceil(MAX_LANES)])
    }

    /// Grows to at least `len` floats, new ones `value`.
    fn grow_to(&mut self, len: usize, value: f32) {
        let lines = len.div_ceil(MAX_LANES);
        if self.0.len() < lines {
            self.0.resize(lines, Line([value; MAX_LANES]));
        }
    }
}

impl std::ops::Deref for Lines {
    type Target = [f32];

    fn deref(&self) -> &[f32] {
        // SAFETY: a `Line` is MAX_LANES floats with no padding (repr(C), 64 bytes),
        // so the vector's lines are one run of floats.
        unsafe { std::slice::from_raw_parts(self.0.as_ptr().cast(), self.0.len() * MAX_LANES) }
    }
}

impl std::ops::DerefMut for Lines {
    fn deref_mut(&mut self) -> &mut [f32] {
        // SAFETY: as in `deref`.
        unsafe {
            std::slice::from_raw_parts_mut(self.0.as_mut_ptr().cast(), self.0.len() * MAX_LANES)
        }
    }
}

/// The widest vector; strides are multiples of it so every path runs whole blocks.
const MAX_LANES: usize = 16;

impl Workspace {
    /// Whether a sweep of `group` session frames (`queries` holding what
    /// [`write_queries`] makes of them, `ends` one entry each) fits this workspace.
    fn fits(&self, queries: &[f32], ends: &[(f32, f32)], group: usize) -> bool {
        self.dims > 0
            && self.m > 0
            && queries.len() == group * (self.dims + 1)
            && ends.len() == group
    }

    /// Where reference frame j's dimension k is in `reference`; a vector of up to
    /// `MAX_LANES - j % MAX_LANES` lanes may load from there.
    fn offset(dims: usize, j: usize, k: usize) -> usize {
        Self::block_offset(dims, j / MAX_LANES, k) + j % MAX_LANES
    }

    /// [`Workspace::offset`] of the first frame of block `block` of `MAX_LANES`
    /// frames, written without the division and remainder, which the compiler
    /// cannot remove from `offset(dims, block * MAX_LANES, k)` (the product might
    /// wrap).
    fn block_offset(dims: usize, block: usize, k: usize) -> usize {
        (block * dims + k) * MAX_LANES
    }

    fn new(reference: &Reference) -> Self {
        let (m, dims) = (reference.frames, reference.dims);
        let stride = m.div_ceil(MAX_LANES) * MAX_LANES;
        let mut padded = Lines::filled(dims * stride, 0.0);
        for (k, values) in reference.by_dim.chunks_exact(m).enumerate() {
            for (j, &v) in values.iter().enumerate() {
                padded[Self::offset(dims, j, k)] = v;
            }
        }
        let mut norms = Lines::filled(stride, 0.0);
        norms[..m].copy_from_slice(&reference.norms);
        let len = FRONT + stride;
        let mut ws = Workspace {
            m,
            dims,
            stride,
            reference: padded,
            norms,
            prev: ColumnState::new(len),
            prev2: ColumnState::new(len),
            last: ColumnState::new(len),
            last2: ColumnState::new(len),
            tile: Lines::filled(0, f32::INFINITY),
        };
        // As `Columns::new`: column -1 offers a free start at session frame 0, column
        // -2 nothing; every start is 0.
        ws.prev.cost[FRONT - 1] = 0.0;
        ws
    }

    /// After a sweep of `frames` session frames up to column `last`: its last
    /// columns become the previous ones (with one frame, the old previous column
    /// becomes `prev2`).
    fn advance(&mut self, frames: usize, last: usize) {
        if frames == 1 {
            std::mem::swap(&mut self.prev2, &mut self.prev);
            std::mem::swap(&mut self.prev, &mut self.last);
        } else {
            std::mem::swap(&mut self.prev2, &mut self.last2);
            std::mem::swap(&mut self.prev, &mut self.last);
        }
        // The sweep writes reference frames only; the padding is the scalar's.
        self.prev.set_free_start(last + 1);
        self.prev2.set_free_start(last);
    }
}

/// Session frames as the vector local costs read them, dimension-major: each frame's
/// [`kernel::squared_norm`], then for each dimension k every frame's -2 x value k
/// (exact). Value k of frame f of n is at `k * n + f` (the norm is k = 0), so one
/// dimension's values for all the frames are adjacent, ready to broadcast.
fn write_queries(frames: &[f32], dims: usize, out: &mut Vec<f32>) {
    out.clear();
    out.extend(frames.chunks_exact(dims).map(kernel::squared_norm));
    for k in 0..dims {
        out.extend(frames.chunks_exact(dims).map(|frame| -2.0 * frame[k]));
    }
}

/// The driver of the vector paths. `sweep(ws, queries, ends, i)` computes the
/// columns of consecutive session frames from frame i, given as [`write_queries`]
/// makes them, in one sweep over the reference and writes each column's last cell
/// (cost, start) to `ends`; it is called with `group` frames at a time, and with
/// single frames for the remainder.
fn run(
    reference: &Reference,
    session: Series<'_>,
    group: usize,
    mut sweep: impl FnMut(&mut Workspace, &[f32], &mut [(f32, f32)], usize),
) -> Vec<EndMatch> {
    let (m, n, dims) = (reference.frames, session.frames(), session.dims);
    let mut ws = Workspace::new(reference);
    let mut out = Vec::with_capacity(n);
    let mut ends = vec![(f32::INFINITY, 0.0); group];
    let mut queries = Vec::with_capacity(group * (dims + 1));
    let mut i = 0;
    while i < n {
        let count = if i + group <= n { group } else { 1 };
        let (Some(frames), Some(ends)) = (
            session.data.get(i * dims..(i + count) * dims),
            ends.get_mut(..count),
        ) else {
            break;
        };
        write_queries(frames, dims, &mut queries);
        sweep(&mut ws, &queries, ends, i);
        out.extend(
            ends.iter()
                .enumerate()
                .map(|(f, &(cost, start))| kernel::end_match_from(cost, start as u32, i + f, m)),
        );
        ws.advance(count, i + count - 1);
        i += count;
    }
    out
}
