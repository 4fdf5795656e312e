//! Fuzzes the matching kernel's vector paths against the scalar kernel: for any
//! reference and session (sizes, dimensions and values from the input, NaN,
//! infinities and extremes included), every path this CPU can run must give the
//! scalar path's numbers to the bit, and none may panic.
#![no_main]

use furi::matching::simd::{self, KernelPath};
use furi::matching::{Reference, Series, kernel};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let [dims, m, rest @ ..] = data else {
        return;
    };
    // Up to 40 dimensions (the tile path starts above 3) and 64 reference frames.
    let dims = usize::from(dims % 40) + 1;
    let m = usize::from(m % 64) + 1;
    let values: Vec<f32> = rest
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let Some((reference, session)) = values.split_at_checked(m * dims) else {
        return;
    };
    let session = &session[..session.len() / dims * dims];
    let reference = Reference::new(Series::new(reference, dims));
    let session = Series::new(session, dims);
    let scalar = kernel::subsequence_scalar(&reference, session);
    for path in simd::available_paths() {
        if path == KernelPath::Scalar {
            continue;
        }
        let other = simd::subsequence_with(path, &reference, session);
        assert_eq!(scalar.len(), other.len(), "{path}");
        for (i, (a, b)) in scalar.iter().zip(&other).enumerate() {
            let same_cost =
                a.cost.to_bits() == b.cost.to_bits() || (a.cost.is_nan() && b.cost.is_nan());
            assert!(
                same_cost && a.start == b.start,
                "{path}, frame {i}: {a:?} against {b:?}"
            );
        }
    }
});
