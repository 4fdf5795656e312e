//! The kernel benchmarks' workload generator, shared by `kernel` and `kernel_fastest`.

/// A random walk of `frames` x `dims` from a splitmix64 stream (smooth like motion
/// capture, so the recurrence's choices are not degenerate), reflected at +-`bound`
/// (an infinite bound: the plain walk).
pub(crate) fn walk(frames: usize, dims: usize, seed: u64, bound: f32) -> Vec<f32> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let mut pos = vec![0.0f32; dims];
    let mut out = Vec::with_capacity(frames * dims);
    for _ in 0..frames {
        for p in &mut pos {
            *p += next();
            if p.abs() > bound {
                *p = p.signum() * (2.0 * bound - p.abs());
            }
            out.push(*p);
        }
    }
    out
}
