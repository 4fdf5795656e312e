//! The text readers' fastest of 30 runs on the 3-minute 120 Hz, 32-marker session
//! (the workload of `furi bench-workload` and `benches/pipeline.rs`) as furi CSV and
//! as TRC, in memory: the fast readers on rayon's pool (`RAYON_NUM_THREADS=1` for
//! one core) and the readers before them, in turn in the same run.
//!
//! `cargo bench --bench readers_fastest` (or `-- trc` for some readers only). Each figure is given as wall time and
//! as the process's CPU time (all threads): bytes per CPU second is the throughput
//! per core, which other jobs on a shared machine do not change. On a machine shared with other jobs the
//! fastest of many runs is what the code itself can do (see `kernel_fastest`).

use furi::readers::{ReadOptions, native_csv, trc};
use furi::units::{Hz, Seconds};
use std::hint::black_box;
use std::time::{Duration, Instant};

const RUNS: usize = 30;

/// A reader to time: its name, the bytes it reads, and the reading.
type Case<'a> = (&'static str, usize, Box<dyn Fn() + 'a>);

/// The CPU time this process has used, all its threads together: what a run costs
/// whatever the other jobs on the machine take of its wall time.
fn process_cpu_time() -> Duration {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through the valid pointer given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// The fastest run's wall time, and the smallest CPU time a run took.
fn fastest(mut run: impl FnMut()) -> (Duration, Duration) {
    let mut wall = Duration::MAX;
    let mut cpu = Duration::MAX;
    for _ in 0..RUNS {
        let (start, start_cpu) = (Instant::now(), process_cpu_time());
        run();
        wall = wall.min(start.elapsed());
        cpu = cpu.min(process_cpu_time() - start_cpu);
    }
    (wall, cpu)
}

fn main() {
    let session =
        furi::synth::long_session(7, Hz(120.0), Seconds(180.0)).expect("synthetic session");
    let mut csv = Vec::new();
    native_csv::write_with_precision(&session, 1, &mut csv).expect("writing to memory");
    let mut trc_bytes = Vec::new();
    trc::write_with_precision(&session, Some(1), &mut trc_bytes).expect("writing to memory");
    let options = ReadOptions::default();
    println!(
        "fastest of {RUNS} runs, {} threads; furi CSV {} bytes, TRC {} bytes",
        rayon::current_num_threads(),
        csv.len(),
        trc_bytes.len()
    );
    let cases: [Case; 4] = [
        (
            "native_csv",
            csv.len(),
            Box::new(|| {
                black_box(native_csv::read(black_box(&csv)).unwrap());
            }),
        ),
        (
            "native_csv_csv_crate",
            csv.len(),
            Box::new(|| {
                black_box(native_csv::read_with_csv_crate(black_box(&csv)).unwrap());
            }),
        ),
        (
            "trc",
            trc_bytes.len(),
            Box::new(|| {
                black_box(trc::read(black_box(&trc_bytes), &options).unwrap());
            }),
        ),
        (
            "trc_line_by_line",
            trc_bytes.len(),
            Box::new(|| {
                black_box(trc::read_line_by_line(black_box(&trc_bytes), &options).unwrap());
            }),
        ),
    ];
    // (cargo bench passes `--bench`; other words choose the readers by name.)
    let chosen: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    for (name, bytes, run) in &cases {
        if !chosen.is_empty() && !chosen.iter().any(|c| name.contains(c.as_str())) {
            continue;
        }
        let (wall, cpu) = fastest(run);
        let rate = |d: Duration| *bytes as f64 / d.as_secs_f64() / 1e9;
        println!(
            "{name:22} wall {:7.2} ms {:6.3} GB/s   cpu {:7.2} ms {:6.3} GB/s per core",
            wall.as_secs_f64() * 1e3,
            rate(wall),
            cpu.as_secs_f64() * 1e3,
            rate(cpu)
        );
    }
}
