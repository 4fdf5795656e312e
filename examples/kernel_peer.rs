//! furi's side of the peer comparison in `benches/peers/`: reads a reference and a
//! session written as little-endian f32 rows, runs the dispatched subsequence kernel
//! and prints its time, throughput, best match and peak memory as `key=value` lines.
//!
//! `cargo run --release --example kernel_peer -- REFERENCE.f32 SESSION.f32 DIMS [REPEATS]`

use std::time::Instant;

use anyhow::{Context, bail};
use furi::matching::{self, Reference, Series, simd};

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

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let [_, reference, session, dims, rest @ ..] = args.as_slice() else {
        bail!("usage: kernel_peer REFERENCE.f32 SESSION.f32 DIMS [REPEATS]");
    };
    let dims: usize = dims.parse().context("DIMS")?;
    let repeats: usize = rest
        .first()
        .map(|r| r.parse())
        .transpose()
        .context("REPEATS")?
        .unwrap_or(3);
    let (reference, session) = (read_f32(reference)?, read_f32(session)?);
    if dims == 0 || reference.len() % dims != 0 || session.len() % dims != 0 || reference.is_empty()
    {
        bail!("the files do not hold whole rows of {dims} values");
    }
    let reference = Reference::new(Series::new(&reference, dims));
    let session = Series::new(&session, dims);
    let (m, n) = (reference.frames, session.frames());
    let mut best_seconds = f64::INFINITY;
    let mut ends = Vec::new();
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        ends = matching::subsequence(&reference, session);
        best_seconds = best_seconds.min(t.elapsed().as_secs_f64());
    }
    let (end, best) = ends
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        .context("empty session")?;
    println!("path={}", simd::best_path());
    println!("m={m}\nn={n}\ndims={dims}");
    println!("seconds={best_seconds:.6}");
    println!("cells_per_second={:.4e}", (m * n) as f64 / best_seconds);
    println!(
        "best_start={}\nbest_end={end}\nbest_cost={}",
        best.start, best.cost
    );
    if let Some(mib) = peak_mib() {
        println!("peak_mib={mib:.1}");
    }
    Ok(())
}
