//! The kernel's fastest of 40 runs, for each dispatch path this CPU can run, on the
//! workload of `benches/kernel.rs` (M = 2,400, N = 21,600; the plain and the bounded
//! random walk) at D = 3, 9, 30 and 42.
//!
//! `cargo bench --bench kernel_fastest` (or `-- 3 30` for some dimensions only).
//!
//! On a machine shared with other jobs a median moves with their load; the fastest
//! of many runs is what the code itself can do, and is the figure to compare two
//! builds by (run in turn).

use std::hint::black_box;
use std::time::{Duration, Instant};

use furi::matching::simd::{self, KernelPath};
use furi::matching::{Reference, Series};

#[path = "shared/walk.rs"]
mod walk;
use walk::walk;

const M: usize = 2_400;
const N: usize = 21_600;
const RUNS: usize = 40;

fn main() {
    // (cargo bench passes `--bench`; numbers choose the dimensions.)
    let chosen: Vec<usize> = std::env::args().filter_map(|a| a.parse().ok()).collect();
    let dims_list = if chosen.is_empty() {
        vec![3, 9, 30, 42]
    } else {
        chosen
    };
    println!("fastest of {RUNS} runs, M = {M}, N = {N}, cells/s");
    for dims in dims_list {
        for (walk_name, bound) in [("walk", f32::INFINITY), ("bounded", 10.0)] {
            let reference = walk(M, dims, 1, bound);
            let session = walk(N, dims, 2, bound);
            let reference = Reference::new(Series::new(&reference, dims));
            for path in simd::available_paths() {
                let fastest = fastest_run(path, &reference, Series::new(&session, dims));
                let cells = (M * N) as f64 / fastest.as_secs_f64();
                println!(
                    "kernel d{dims} {walk_name:8} {:7} {:8.2} ms  {cells:.3e}",
                    path.name(),
                    fastest.as_secs_f64() * 1e3,
                );
            }
        }
    }
}

fn fastest_run(path: KernelPath, reference: &Reference, session: Series<'_>) -> Duration {
    (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            black_box(simd::subsequence_with(path, reference, session));
            start.elapsed()
        })
        .min()
        .unwrap_or_default()
}
