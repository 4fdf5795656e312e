//! Cells per second of the subsequence kernel, for each dispatch path this CPU can
//! run, on the workload (a 20 s reference, M = 2,400 frames, in a 3 min
//! session, N = 21,600, at 120 Hz), plus growth in N for the fastest path.
//!
//! `cargo bench --bench kernel`; throughput is reported in elements = cells (M x N).
//!
//! Each path, and growth, is measured on two kinds of series: the plain random walk,
//! which drifts ever further from the reference as N grows (more blocks of cells
//! then hold candidates of different starts, which are compared by their weights),
//! and a walk reflected into the reference's range, as a dancer stays in the room.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use furi::matching::simd::{self, KernelPath};
use furi::matching::{Reference, Series};

#[path = "shared/walk.rs"]
mod walk;
use walk::walk;

const M: usize = 2_400;
const N: usize = 21_600;

fn paths(c: &mut Criterion) {
    // The plain walk (`kernel/d3`, `kernel/d30`) and the bounded one
    // (`kernel/d3_bounded`, ...), whose values stay in range as the matcher's
    // features (unit vectors and rates) do.
    for (dims, suffix, bound) in [
        (3, "", f32::INFINITY),
        (30, "", f32::INFINITY),
        (3, "_bounded", 10.0),
        (30, "_bounded", 10.0),
    ] {
        let reference = walk(M, dims, 1, bound);
        let session = walk(N, dims, 2, bound);
        let reference = Reference::new(Series::new(&reference, dims));
        let mut group = c.benchmark_group(format!("kernel/d{dims}{suffix}"));
        group.throughput(Throughput::Elements((M * N) as u64));
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(3));
        for path in simd::available_paths() {
            bench_match(&mut group, path, path, &reference, &session, dims);
        }
        group.finish();
    }
}

/// One benchmark: the reference matched in the session along `path`.
fn bench_match(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: impl std::fmt::Display,
    path: KernelPath,
    reference: &Reference,
    session: &[f32],
    dims: usize,
) {
    group.bench_function(BenchmarkId::from_parameter(id), |b| {
        b.iter(|| {
            simd::subsequence_with(
                path,
                black_box(reference),
                Series::new(black_box(session), dims),
            )
        })
    });
}

fn growth(c: &mut Criterion) {
    let dims = 3;
    let path: KernelPath = simd::best_path();
    let reference = walk(M, dims, 1, f32::INFINITY);
    let reference = Reference::new(Series::new(&reference, dims));
    for (name, bound) in [("walk", f32::INFINITY), ("bounded", 10.0)] {
        let mut group = c.benchmark_group(format!("kernel/growth_d3_{path}_{name}"));
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(500));
        group.measurement_time(Duration::from_secs(5));
        for n in [N, 86_400, 432_000] {
            let session = walk(n, dims, 2, bound);
            group.throughput(Throughput::Elements((M * n) as u64));
            bench_match(&mut group, n, path, &reference, &session, dims);
        }
        group.finish();
    }
}

criterion_group!(benches, paths, growth);
criterion_main!(benches);
