//! Every kernel path this CPU can run gives exactly the scalar kernel's answer:
//! the same normalised cost (compared bit for bit) and the same start for every
//! session frame, on sizes that leave remainders in every vector width, on data
//! that makes the recurrence's choices hard (ties, zeros, unreachable ends) and on
//! data of extreme magnitudes (products that overflow or underflow). A path this
//! CPU lacks is checked by its own ignored test, run with `--ignored` on a CPU that
//! has it (the sweep it shares is checked here through the portable lanes of the
//! unit tests).

use furi::matching::simd::{self, KernelPath};
use furi::matching::{EndMatch, Reference, Series, kernel, subsequence};
use proptest::prelude::*;

/// splitmix64: a small deterministic generator, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-0.5, 0.5).
    fn step(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// How a test series is made.
#[derive(Clone, Copy, Debug)]
enum Data {
    /// Smooth like motion capture.
    RandomWalk,
    /// Small integers: many exactly equal costs, zero local costs, ties everywhere.
    SmallIntegers,
    /// The same frame throughout: every local cost against a copy is zero.
    Constant,
    /// Values of extreme magnitudes: cross products that overflow to infinity or
    /// underflow.
    Extreme,
    /// Zeros and neighbouring tiny values (local costs down to 2^-100): many equal
    /// cross products, decided by the exact comparison.
    Tiny,
}

fn series(rng: &mut Rng, data: Data, frames: usize, dims: usize) -> Vec<f32> {
    let mut pos = vec![0.0f32; dims];
    let mut out = Vec::with_capacity(frames * dims);
    for _ in 0..frames {
        for p in &mut pos {
            *p = match data {
                Data::RandomWalk => *p + rng.step(),
                Data::SmallIntegers => rng.below(3) as f32,
                Data::Constant => 1.5,
                Data::Tiny => {
                    let smallest = 1.0 / (1u64 << 27) as f32;
                    match rng.below(3) {
                        0 => 0.0,
                        // Neighbouring floats: local costs down to 2^-100.
                        1 => f32::from_bits(smallest.to_bits() + rng.below(3) as u32),
                        _ => (1.0 + rng.below(64) as f32) * smallest,
                    }
                }
                Data::Extreme => match rng.below(4) {
                    0 => 1e-30 * rng.step(),
                    1 => 1e15 * rng.step(),
                    2 => 0.0,
                    _ => rng.step(),
                },
            };
            out.push(*p);
        }
    }
    out
}

fn same(a: &[EndMatch], b: &[EndMatch]) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!("{} ends against {}", a.len(), b.len()));
    }
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if x.cost.to_bits() != y.cost.to_bits() || x.start != y.start {
            return Err(format!("frame {i}: {x:?} against {y:?}"));
        }
    }
    Ok(())
}

/// Runs every path this CPU has on one problem against the scalar kernel.
fn check(reference: &[f32], session: &[f32], dims: usize) -> Result<(), String> {
    check_on(&simd::available_paths(), reference, session, dims)
}

fn check_on(
    paths: &[KernelPath],
    reference: &[f32],
    session: &[f32],
    dims: usize,
) -> Result<(), String> {
    let r = Reference::new(Series::new(reference, dims));
    let s = Series::new(session, dims);
    let expected = kernel::subsequence_scalar(&r, s);
    for &path in paths {
        same(&simd::subsequence_with(path, &r, s), &expected)
            .map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}

fn check_sizes(data: Data, seed: u64, sizes: &[(usize, usize, usize)]) {
    check_sizes_on(&simd::available_paths(), data, seed, sizes);
}

fn check_sizes_on(paths: &[KernelPath], data: Data, seed: u64, sizes: &[(usize, usize, usize)]) {
    let mut rng = Rng(seed);
    for &(m, n, dims) in sizes {
        let reference = series(&mut rng, data, m, dims);
        let session = series(&mut rng, data, n, dims);
        if let Err(e) = check_on(paths, &reference, &session, dims) {
            panic!("{data:?} M = {m}, N = {n}, D = {dims}: {e}");
        }
    }
}

/// Reference lengths around every vector width (4, 8, 16) and the 4-frame groups.
const LENGTHS: [usize; 12] = [1, 2, 3, 5, 7, 8, 15, 16, 17, 31, 33, 100];
const DIMS: [usize; 7] = [1, 2, 3, 7, 16, 30, 33];

fn all_sizes() -> Vec<(usize, usize, usize)> {
    let mut sizes = Vec::new();
    for (k, &m) in LENGTHS.iter().enumerate() {
        let dims = DIMS[k % DIMS.len()];
        // Sessions longer than the reference, shorter, and shorter than half of it
        // (no match can end anywhere), with lengths that leave group remainders.
        for n in [
            3 * m + 5,
            m + 1,
            m,
            m.saturating_sub(1).max(1),
            (m / 2).max(1),
            1,
        ] {
            sizes.push((m, n, dims));
        }
    }
    for dims in DIMS {
        sizes.push((37, 121, dims));
    }
    sizes
}

#[test]
fn every_path_matches_the_scalar_kernel_on_random_walks() {
    check_sizes(Data::RandomWalk, 1, &all_sizes());
}

#[test]
fn every_path_matches_the_scalar_kernel_where_costs_tie() {
    check_sizes(Data::SmallIntegers, 2, &all_sizes());
}

#[test]
fn every_path_matches_the_scalar_kernel_on_constant_data() {
    check_sizes(Data::Constant, 3, &[(17, 60, 3), (16, 16, 1), (40, 19, 2)]);
}

#[test]
fn every_path_matches_the_scalar_kernel_on_extreme_values() {
    check_sizes(Data::Extreme, 4, &all_sizes());
}

#[test]
fn every_path_matches_the_scalar_kernel_on_tiny_values() {
    check_sizes(Data::Tiny, 11, &all_sizes());
}

#[test]
fn every_path_matches_the_scalar_kernel_on_a_long_session() {
    // Long enough for long paths, whose candidates' normalised costs are close
    // (the cases the cross products leave to the exact comparison).
    check_sizes(Data::RandomWalk, 5, &[(203, 3001, 3), (64, 2000, 30)]);
}

/// A path on every kind of data, for a CPU that has it (`subsequence_with` would
/// quietly give the scalar's numbers elsewhere, so the test insists on the CPU).
fn check_path_everywhere(path: KernelPath) {
    assert!(
        simd::available_paths().contains(&path),
        "this CPU cannot run the {path} path"
    );
    let sizes = all_sizes();
    check_sizes_on(&[path], Data::RandomWalk, 1, &sizes);
    check_sizes_on(&[path], Data::SmallIntegers, 2, &sizes);
    check_sizes_on(&[path], Data::Extreme, 4, &sizes);
    check_sizes_on(&[path], Data::Tiny, 11, &sizes);
    check_sizes_on(
        &[path],
        Data::RandomWalk,
        5,
        &[(203, 3001, 3), (64, 2000, 30)],
    );
}

#[test]
#[ignore = "needs a CPU with AVX-512F: run with --ignored on one (fails where it is missing)"]
fn the_avx512_path_matches_the_scalar_kernel() {
    check_path_everywhere(KernelPath::Avx512);
}

#[test]
#[ignore = "needs a CPU with AVX2 and FMA: run with --ignored on one (fails where they are missing)"]
fn the_avx2_path_matches_the_scalar_kernel() {
    check_path_everywhere(KernelPath::Avx2);
}

#[test]
fn a_reference_longer_than_twice_the_session_matches_nowhere_on_every_path() {
    let mut rng = Rng(6);
    let reference = series(&mut rng, Data::RandomWalk, 50, 3);
    let session = series(&mut rng, Data::RandomWalk, 24, 3);
    let r = Reference::new(Series::new(&reference, 3));
    for path in simd::available_paths() {
        let out = simd::subsequence_with(path, &r, Series::new(&session, 3));
        assert_eq!(out.len(), 24);
        assert!(out.iter().all(|e| e.cost == f32::INFINITY), "{path}");
    }
}

#[test]
fn missing_values_give_the_scalar_choices() {
    // NaN (a marker gap) poisons costs; which NaN comes out may differ between
    // instruction sets, but the starts and every other cost must not.
    let mut rng = Rng(7);
    let reference = series(&mut rng, Data::RandomWalk, 40, 3);
    let mut session = series(&mut rng, Data::RandomWalk, 150, 3);
    session[3 * 70 + 1] = f32::NAN;
    let r = Reference::new(Series::new(&reference, 3));
    let s = Series::new(&session, 3);
    let expected = kernel::subsequence_scalar(&r, s);
    assert!(expected.iter().any(|e| e.cost.is_nan()));
    for path in simd::available_paths() {
        for (i, (x, y)) in simd::subsequence_with(path, &r, s)
            .iter()
            .zip(&expected)
            .enumerate()
        {
            let cost_same =
                x.cost.to_bits() == y.cost.to_bits() || (x.cost.is_nan() && y.cost.is_nan());
            assert!(
                cost_same && x.start == y.start,
                "{path} frame {i}: {x:?} against {y:?}"
            );
        }
    }
}

#[test]
fn the_dispatched_kernel_is_one_of_the_paths_and_agrees() {
    let best = simd::best_path();
    assert!(simd::available_paths().contains(&best));
    assert!(simd::available_paths().contains(&KernelPath::Scalar));
    let mut rng = Rng(8);
    let reference = series(&mut rng, Data::RandomWalk, 45, 3);
    let session = series(&mut rng, Data::RandomWalk, 300, 3);
    let r = Reference::new(Series::new(&reference, 3));
    let s = Series::new(&session, 3);
    same(&subsequence(&r, s), &kernel::subsequence_scalar(&r, s)).unwrap();
}

#[test]
fn a_path_the_cpu_lacks_falls_back_to_the_scalar_numbers() {
    let mut rng = Rng(10);
    let reference = series(&mut rng, Data::RandomWalk, 20, 3);
    let session = series(&mut rng, Data::RandomWalk, 70, 3);
    let r = Reference::new(Series::new(&reference, 3));
    let s = Series::new(&session, 3);
    let expected = kernel::subsequence_scalar(&r, s);
    for path in [
        KernelPath::Scalar,
        KernelPath::Avx2,
        KernelPath::Avx512,
        KernelPath::Neon,
    ] {
        same(&simd::subsequence_with(path, &r, s), &expected).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn every_path_matches_the_scalar_kernel(
        m in 1usize..70,
        n in 1usize..160,
        dims in prop::sample::select(vec![1usize, 2, 3, 4, 7, 16, 30, 33]),
        kind in 0u8..4,
        seed in any::<u64>(),
    ) {
        let data = [Data::RandomWalk, Data::SmallIntegers, Data::Extreme, Data::Tiny][kind as usize];
        let mut rng = Rng(seed);
        let reference = series(&mut rng, data, m, dims);
        let session = series(&mut rng, data, n, dims);
        prop_assert!(check(&reference, &session, dims).is_ok(), "{:?}", check(&reference, &session, dims));
    }

    #[test]
    fn every_path_matches_the_scalar_kernel_on_arbitrary_values(
        m in 1usize..40,
        n in 1usize..100,
        dims in 1usize..5,
        values in prop::collection::vec(-1e3f32..1e3, 0..600),
    ) {
        // Values from proptest's own distribution, reused cyclically.
        let take = |count: usize, offset: usize| -> Vec<f32> {
            (0..count).map(|k| values.get((k + offset) % values.len().max(1)).copied().unwrap_or(0.5)).collect()
        };
        let reference = take(m * dims, 0);
        let session = take(n * dims, 7);
        prop_assert!(check(&reference, &session, dims).is_ok(), "{:?}", check(&reference, &session, dims));
    }
}
