//! One-pass subsequence DTW with the start carried along the path (SPRING,
//! Sakurai, Faloutsos, Yamamuro, ICDE 2007): for every session frame taken as the
//! end of a match, the best length-normalised cost of matching the whole reference
//! and the session frame where that match starts. O(N M) time, O(M) memory.
//!
//! Step pattern: Sakoe and Chiba's symmetric pattern with slope constraint P = 1
//! (steps (1,1), (2,1), (1,2); the slope stays between 1/2 and 2). The weights make
//! every path from (s, 0) to (e, M-1) weigh (e - s + 1) + M exactly, so the cost
//! divided by that is comparable between matches of different length, which keeps
//! the matcher from preferring short matches (the paper's furi came out too short).
//! At each cell the predecessor with the lowest normalised cost is kept, the costs
//! compared exactly ([`normalised_less`]): no rounding of a quotient decides a
//! near-tie, and candidates with the same start compare by cost alone, which the
//! vector paths exploit.
//!
//! Local cost: squared Euclidean distance between feature vectors, as
//! |r|^2 + |s|^2 - 2 r.s with fused multiply-adds (see [`squared_distances`]): one
//! fused multiply-add per dimension and cell, where the difference form needs a
//! subtraction, a multiplication and an addition, so the vector kernels run about
//! twice as fast on many dimensions. The recurrence and its arithmetic are fixed here;
//! the SIMD paths in [`super::simd`] must reproduce them to the bit.

/// The step pattern's slope limit: a match spans from 1/this to this many times the
/// reference's frames.
pub(crate) const SLOPE_LIMIT: f64 = 2.0;

/// A feature series: `frames` rows of `dims` values, row-major.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    pub data: &'a [f32],
    pub dims: usize,
}

impl<'a> Series<'a> {
    pub fn new(data: &'a [f32], dims: usize) -> Self {
        debug_assert!(dims > 0 && data.len().is_multiple_of(dims));
        Series { data, dims }
    }

    pub fn frames(&self) -> usize {
        self.data.len().checked_div(self.dims).unwrap_or(0)
    }

    pub fn row(&self, i: usize) -> &'a [f32] {
        &self.data[i * self.dims..(i + 1) * self.dims]
    }
}

/// The reference stored column-major (one contiguous run of M values per
/// dimension) so that a session frame's distances to all reference frames are one
/// vectorisable loop.
#[derive(Clone, Debug)]
pub struct Reference {
    pub frames: usize,
    pub dims: usize,
    /// `by_dim[k * frames + j]`
    pub by_dim: Vec<f32>,
    /// `norms[j]`: [`squared_norm`] of reference frame j.
    pub norms: Vec<f32>,
}

impl Reference {
    pub fn new(series: Series<'_>) -> Self {
        let (frames, dims) = (series.frames(), series.dims);
        let mut by_dim = vec![0.0; frames * dims];
        for j in 0..frames {
            for (k, v) in series.row(j).iter().enumerate() {
                by_dim[k * frames + j] = *v;
            }
        }
        let norms = (0..frames).map(|j| squared_norm(series.row(j))).collect();
        Reference {
            frames,
            dims,
            by_dim,
            norms,
        }
    }

    pub fn dim(&self, k: usize) -> &[f32] {
        &self.by_dim[k * self.frames..(k + 1) * self.frames]
    }
}

/// The best match of the whole reference ending at one session frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndMatch {
    /// Accumulated cost divided by the path weight (e - start + 1) + M; infinite
    /// where no match can end here.
    pub cost: f32,
    /// First session frame of the match.
    pub start: u32,
}

/// Working columns, two entries of padding in front: index `j + 2` is reference
/// frame j; index 1 is the virtual frame -1 (a free start), index 0 frame -2 (never
/// reachable).
pub(crate) struct Columns {
    pub local_prev: Vec<f32>,
    pub local_cur: Vec<f32>,
    pub cost_prev2: Vec<f32>,
    pub cost_prev: Vec<f32>,
    pub cost_cur: Vec<f32>,
    /// Each cell's path weight (i + 1 - s) + (j + 1), an exact integer in f64, which
    /// gives its start s and, plus the step's weight, its successors' weights.
    pub weight_prev2: Vec<f64>,
    pub weight_prev: Vec<f64>,
    pub weight_cur: Vec<f64>,
}

pub(crate) const PAD: usize = 2;

impl Columns {
    pub(crate) fn new(m: usize) -> Self {
        let inf = vec![f32::INFINITY; m + PAD];
        let mut cols = Columns {
            local_prev: inf.clone(),
            local_cur: inf.clone(),
            cost_prev2: inf.clone(),
            cost_prev: inf.clone(),
            cost_cur: inf,
            weight_prev2: vec![0.0; m + PAD],
            weight_prev: vec![0.0; m + PAD],
            weight_cur: vec![0.0; m + PAD],
        };
        // Column -1 offers a free start at session frame 0. Every path starts at 0:
        // weight j + 1 in column -1, j in column -2. The free start's weight, at
        // frame -1, is 0 in every column, and no column writes it.
        cols.cost_prev[1] = 0.0;
        for j in 0..m {
            cols.weight_prev[j + PAD] = (j + 1) as f64;
            cols.weight_prev2[j + PAD] = j as f64;
        }
        cols
    }

    /// Makes the column just computed the previous one.
    pub(crate) fn advance(&mut self) {
        std::mem::swap(&mut self.local_prev, &mut self.local_cur);
        std::mem::swap(&mut self.cost_prev2, &mut self.cost_prev);
        std::mem::swap(&mut self.cost_prev, &mut self.cost_cur);
        std::mem::swap(&mut self.weight_prev2, &mut self.weight_prev);
        std::mem::swap(&mut self.weight_prev, &mut self.weight_cur);
        // A path may start fresh at the next session frame (weight 0).
        self.cost_prev[1] = 0.0;
        self.cost_prev[0] = f32::INFINITY;
    }
}

/// Squared distances from one session frame to every reference frame, into
/// `out[PAD..]`.
pub(crate) fn local_costs_scalar(reference: &Reference, frame: &[f32], out: &mut [f32]) {
    squared_distances(reference, frame, &mut out[PAD..]);
}

/// |v|^2, the squares summed over the dimensions in order with fused multiply-adds:
/// the one definition of a frame's norm that every path uses.
pub(crate) fn squared_norm(v: &[f32]) -> f32 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has FMA (checked just above).
        return unsafe { squared_norm_fma(v) };
    }
    squared_norm_in_order(v)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn squared_norm_fma(v: &[f32]) -> f32 {
    squared_norm_in_order(v)
}

#[inline(always)]
fn squared_norm_in_order(v: &[f32]) -> f32 {
    v.iter().fold(0.0, |acc, &x| x.mul_add(x, acc))
}

/// The local cost from the dot-product form, once its sum is complete. Near-equal
/// frames can cancel to a tiny negative number, which is no distance: it becomes 0.
/// A NaN stays NaN (the test is written so that it fails for NaN), as the vector
/// paths' `max(0, x)` keeps it.
#[inline(always)]
pub(crate) fn clamp_cancellation(sum: f32) -> f32 {
    if 0.0 > sum { 0.0 } else { sum }
}

/// Squared distances from one frame s to every reference frame r, into `out` (one per
/// reference frame): `(|r|^2 + |s|^2)`, then `r_k (-2 s_k)` added with one fused
/// multiply-add per dimension k in order, then [`clamp_cancellation`]. Doubling is
/// exact, so the only roundings are the additions the vector paths make too. For
/// features of comparable magnitude (the matcher's are unit vectors and rates) the
/// cancellation error is a few 2^-24 of |r|^2 + |s|^2, far below any difference of
/// posture that matters.
pub(crate) fn squared_distances(reference: &Reference, frame: &[f32], out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has FMA (checked just above).
        return unsafe { squared_distances_fma(reference, frame, out) };
    }
    // Without hardware FMA, `mul_add` is computed in software: slower, the same bits.
    squared_distances_in_order(reference, frame, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn squared_distances_fma(reference: &Reference, frame: &[f32], out: &mut [f32]) {
    squared_distances_in_order(reference, frame, out);
}

/// The loops of [`squared_distances`], one over the reference frames per dimension,
/// which the compiler vectorises.
#[inline(always)]
fn squared_distances_in_order(reference: &Reference, frame: &[f32], out: &mut [f32]) {
    let frame_norm = squared_norm_in_order(frame);
    for (o, &r) in out.iter_mut().zip(&reference.norms) {
        *o = r + frame_norm;
    }
    for (k, &s) in frame.iter().enumerate() {
        let minus_twice = -2.0 * s;
        for (o, &r) in out.iter_mut().zip(reference.dim(k)) {
            *o = r.mul_add(minus_twice, *o);
        }
    }
    for o in out.iter_mut() {
        *o = clamp_cancellation(*o);
    }
}

/// Whether cost `a` over path weight `la` is below cost `b` over `lb`, exactly: as
/// `a lb < b la`, in f64, where the product of an f32 (24 significant bits) and an
/// integer weight below 2^29 is exact, so the comparison is that of the two real
/// quotients. Weights are positive, so an infinite cost is never less, and a NaN
/// never less nor more. With equal weights it is `a < b`.
#[inline(always)]
pub(crate) fn normalised_less(a: f32, la: f64, b: f32, lb: f64) -> bool {
    f64::from(a) * lb < f64::from(b) * la
}

/// A cell's predecessor as a candidate: the cost and the weight of the path
/// through it.
#[derive(Clone, Copy)]
struct Candidate {
    cost: f32,
    weight: f64,
}

/// The step into a cell: diag, replaced by long session if its normalised cost is
/// lower, replaced by long reference if lower still. The vector paths make the same
/// choice in vector form (see `simd::sweep`).
#[inline(always)]
fn choose_step(diag: Candidate, long_session: Candidate, long_reference: Candidate) -> Candidate {
    let less = |a: Candidate, b: Candidate| normalised_less(a.cost, a.weight, b.cost, b.weight);
    let mut best = diag;
    if less(long_session, best) {
        best = long_session;
    }
    if less(long_reference, best) {
        best = long_reference;
    }
    best
}

/// One column of the recurrence (the weights make it independent of the session
/// frame's index).
pub(crate) fn column_scalar(cols: &mut Columns, m: usize) {
    let Columns {
        local_prev,
        local_cur,
        cost_prev2,
        cost_prev,
        cost_cur,
        weight_prev2,
        weight_prev,
        weight_cur,
    } = cols;
    for j in 0..m {
        let x = j + PAD;
        let d = local_cur[x];
        let best = choose_step(
            Candidate {
                cost: cost_prev[x - 1] + 2.0 * d,
                weight: weight_prev[x - 1] + 2.0,
            },
            Candidate {
                cost: cost_prev2[x - 1] + 2.0 * local_prev[x] + d,
                weight: weight_prev2[x - 1] + 3.0,
            },
            Candidate {
                cost: cost_prev[x - 2] + 2.0 * local_cur[x - 1] + d,
                weight: weight_prev[x - 2] + 3.0,
            },
        );
        cost_cur[x] = best.cost;
        weight_cur[x] = best.weight;
    }
}

/// The match ending at session frame i from the reference's last cell: its cost
/// over the weight (i + 1) - s + m. One definition for every path.
pub(crate) fn end_match_from(cost: f32, start: u32, i: usize, m: usize) -> EndMatch {
    let weight = (i + 1) as f32 - start as f32 + m as f32;
    EndMatch {
        cost: cost / weight,
        start,
    }
}

/// The end-of-reference entry of the column just computed.
pub(crate) fn end_match(cols: &Columns, i: usize, m: usize) -> EndMatch {
    let x = m - 1 + PAD;
    // The weight (i + 1 - s) + m gives the start.
    let start = ((i + 1 + m) as f64 - cols.weight_cur[x]) as u32;
    end_match_from(cols.cost_cur[x], start, i, m)
}

/// The scalar kernel: every other path must give the same numbers.
pub fn subsequence_scalar(reference: &Reference, session: Series<'_>) -> Vec<EndMatch> {
    run(reference, session, local_costs_scalar, column_scalar)
}

pub(crate) fn run(
    reference: &Reference,
    session: Series<'_>,
    local_costs: impl Fn(&Reference, &[f32], &mut [f32]),
    column: impl Fn(&mut Columns, usize),
) -> Vec<EndMatch> {
    let m = reference.frames;
    let n = session.frames();
    if m == 0 || n == 0 || reference.dims != session.dims {
        return vec![
            EndMatch {
                cost: f32::INFINITY,
                start: 0
            };
            n
        ];
    }
    let mut cols = Columns::new(m);
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        local_costs(reference, session.row(i), &mut cols.local_cur);
        column(&mut cols, m);
        out.push(end_match(&cols, i, m));
        cols.advance();
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Brute force: for every start, a closed-begin DTW with the same step pattern,
    /// minimising the raw cost; the best normalised over starts for each end.
    pub(crate) fn brute_force(reference: Series<'_>, session: Series<'_>) -> Vec<f32> {
        let (m, n) = (reference.frames(), session.frames());
        let d = |i: usize, j: usize| -> f32 {
            session
                .row(i)
                .iter()
                .zip(reference.row(j))
                .map(|(a, b)| (b - a) * (b - a))
                .sum()
        };
        let mut best = vec![f32::INFINITY; n];
        for s in 0..n {
            let mut acc = vec![vec![f32::INFINITY; m]; n];
            for i in s..n {
                for j in 0..m {
                    let get = |ii: isize, jj: isize| -> f32 {
                        if jj == -1 && ii >= s as isize - 1 {
                            return if ii == s as isize - 1 {
                                0.0
                            } else {
                                f32::INFINITY
                            };
                        }
                        if ii < s as isize || jj < 0 {
                            f32::INFINITY
                        } else {
                            acc[ii as usize][jj as usize]
                        }
                    };
                    let (ii, jj) = (i as isize, j as isize);
                    let a = get(ii - 1, jj - 1) + 2.0 * d(i, j);
                    let b = if i > s {
                        get(ii - 2, jj - 1) + 2.0 * d(i - 1, j) + d(i, j)
                    } else {
                        f32::INFINITY
                    };
                    let c = if j > 0 {
                        get(ii - 1, jj - 2) + 2.0 * d(i, j - 1) + d(i, j)
                    } else {
                        f32::INFINITY
                    };
                    acc[i][j] = a.min(b).min(c);
                }
                let norm = acc[i][m - 1] / ((i - s + 1) + m) as f32;
                if norm < best[i] {
                    best[i] = norm;
                }
            }
        }
        best
    }

    fn wave(n: usize, phase: f32, speed: f32) -> Vec<f32> {
        (0..n)
            .flat_map(|i| {
                let t = i as f32 * speed + phase;
                [t.sin(), (0.7 * t).cos()]
            })
            .collect()
    }

    #[test]
    fn finds_an_embedded_copy_exactly() {
        let reference = wave(20, 0.0, 0.3);
        let mut session = wave(15, 2.0, 0.9);
        let offset = 15;
        session.extend(&reference);
        session.extend(wave(10, 5.0, 0.7));
        let r = Reference::new(Series::new(&reference, 2));
        let out = subsequence_scalar(&r, Series::new(&session, 2));
        let end = offset + 19;
        // Not exactly 0: the dot-product form leaves rounding residues of a few
        // 2^-24 of the frames' squared norms (here about 1).
        assert!(out[end].cost < 1e-6, "{}", out[end].cost);
        assert_eq!(out[end].start as usize, offset);
        let best = out
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
            .unwrap()
            .0;
        assert_eq!(best, end);
    }

    #[test]
    fn time_stretched_copy_is_found_with_its_full_length() {
        // The reference played at half speed: every frame twice.
        let reference = wave(30, 0.0, 0.25);
        let mut session = wave(12, 3.0, 1.1);
        let offset = session.len() / 2;
        for i in 0..30 {
            let row = &reference[i * 2..i * 2 + 2];
            session.extend(row);
            session.extend(row);
        }
        session.extend(wave(12, 1.0, 1.3));
        let r = Reference::new(Series::new(&reference, 2));
        let out = subsequence_scalar(&r, Series::new(&session, 2));
        let (end, best) = out
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
            .unwrap();
        assert!(best.cost < 1e-6, "{}", best.cost);
        assert!(
            (best.start as i64 - offset as i64).abs() <= 1,
            "start {}",
            best.start
        );
        assert!((end as i64 - (offset + 59) as i64).abs() <= 1, "end {end}");
    }

    #[test]
    fn normalised_costs_are_never_below_the_brute_force_optimum() {
        // The one-pass kernel keeps one predecessor per cell by normalised cost; its
        // answer is a real path's cost, so never better than the exhaustive optimum,
        // and on these inputs within a small factor of it.
        let reference = wave(9, 0.5, 0.6);
        let session = wave(40, 0.0, 0.45);
        let r = Reference::new(Series::new(&reference, 2));
        let out = subsequence_scalar(&r, Series::new(&session, 2));
        let exact = brute_force(Series::new(&reference, 2), Series::new(&session, 2));
        for (i, (o, e)) in out.iter().zip(&exact).enumerate() {
            if e.is_finite() {
                assert!(o.cost >= e - 1e-5, "frame {i}: {} < {}", o.cost, e);
            }
        }
        let best_kernel = out.iter().map(|o| o.cost).fold(f32::INFINITY, f32::min);
        let best_exact = exact.iter().copied().fold(f32::INFINITY, f32::min);
        assert!(
            best_kernel <= best_exact * 1.5 + 1e-4,
            "{best_kernel} vs {best_exact}"
        );
    }

    #[test]
    fn a_reference_longer_than_twice_the_session_cannot_match() {
        let reference = wave(30, 0.0, 0.3);
        let session = wave(10, 0.0, 0.3);
        let r = Reference::new(Series::new(&reference, 2));
        let out = subsequence_scalar(&r, Series::new(&session, 2));
        assert!(out.iter().all(|o| o.cost.is_infinite()));
    }
}
