//! furi's side of the peer comparison in `benches/peers/`: reads a session and the
//! references of a story written as little-endian f32 rows, matches every reference
//! in the session with the dispatched subsequence kernel, one after another on one
//! core and all at once on every core (as `furi analyze` matches a story's furi),
//! and prints the times, throughput, best matches and peak memory as `key=value`
//! lines.
//!
//! `cargo run --release --example kernel_peer -- SESSION.f32 DIMS REPEATS REFERENCE.f32...`

use std::time::Instant;

use anyhow::{Context, bail};
use furi::matching::{self, EndMatch, Reference, Series, simd};
use rayon::prelude::*;

fn read_f32(path: &str) -> anyhow::Result<Vec<f32>> {
    let bytes = std::fs::read(path).with_context(|| format!("{path}: cannot read"))?;
    if bytes.len() % 4 != 0 {
        bail!(
            "{path}: {} bytes is not a whole number of f32 values",
            bytes.len()
        );
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect())
}

/// The process's peak resident memory in MiB (Linux), if known.
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// The least time of `repeats` runs of `run`, in seconds, and the last run's result.
fn fastest<T>(repeats: usize, mut run: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        last = Some(run());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, last.expect("at least one run"))
}

/// The best match's end frame and the match.
fn best_match(ends: &[EndMatch]) -> Option<(usize, &EndMatch)> {
    ends.iter()
        .enumerate()
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let [_, session, dims, repeats, references @ ..] = args.as_slice() else {
        bail!("usage: kernel_peer SESSION.f32 DIMS REPEATS REFERENCE.f32...");
    };
    let dims: usize = dims.parse().context("DIMS")?;
    let repeats: usize = repeats.parse().context("REPEATS")?;
    let session = read_f32(session)?;
    let references = references
        .iter()
        .map(|path| read_f32(path))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let whole_rows =
        |values: &[f32]| !values.is_empty() && values.len().is_multiple_of(dims.max(1));
    if dims == 0
        || references.is_empty()
        || !whole_rows(&session)
        || !references.iter().all(|r| whole_rows(r))
    {
        bail!("the files do not hold whole rows of {dims} values, or no reference was given");
    }
    let references: Vec<Reference> = references
        .iter()
        .map(|r| Reference::new(Series::new(r, dims)))
        .collect();
    let session = Series::new(&session, dims);
    let match_one = |reference: &Reference| matching::subsequence(reference, session);
    let (one_core, _) = fastest(repeats, || {
        references.iter().map(match_one).collect::<Vec<_>>()
    });
    let (every_core, matches) = fastest(repeats, || {
        references.par_iter().map(match_one).collect::<Vec<_>>()
    });
    let cells: usize = references.iter().map(|r| r.frames * session.frames()).sum();
    println!("path={}", simd::best_path());
    println!("references={}", references.len());
    println!(
        "m={}\nn={}\ndims={dims}",
        references[0].frames,
        session.frames()
    );
    println!("seconds_one_core={one_core:.6}");
    println!("seconds={every_core:.6}");
    println!("cores={}", rayon::current_num_threads());
    println!("cells_per_second_one_core={:.4e}", cells as f64 / one_core);
    let best: Vec<String> = matches
        .iter()
        .map(|ends| {
            best_match(ends).map_or("none".into(), |(end, m)| format!("{}..{end}", m.start))
        })
        .collect();
    println!("best_matches={}", best.join(","));
    if let Some(mib) = peak_mib() {
        println!("peak_mib={mib:.1}");
    }
    Ok(())
}
