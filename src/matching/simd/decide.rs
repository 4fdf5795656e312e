//! Deciding `fl(a / la) < fl(b / lb)` (the scalar kernel's comparison of two
//! normalised costs) without dividing, where that provably gives the same answer.
//!
//! Three divisions per cell bound a vector kernel by the divider, but the normalised
//! costs are only ever compared, never stored. With a, b the candidate costs and la,
//! lb their exact integer path weights (2 <= l < 2^24), take the rounded cross
//! products `P = fl(a lb)` and `Q = fl(b la)` and the difference of their bit
//! patterns `diff = bits(Q) - bits(P)`: both are non-negative floats, so bit patterns
//! order like values, and diff counts the representable steps between them. (A path
//! that keeps a weight one short forms `fl(b la)` as the fused multiply-add
//! `b (la - 1) + b`: the same exact value, rounded once, so the same Q.) Write
//! x = a/la and y = b/lb (exact reals), u = 2^-24.
//!
//! - `diff <= -1`: P is k >= 1 steps above Q. The exact a lb is at least P minus half
//!   the step below P, the exact b la at most Q plus half the step above Q, and the k
//!   steps between them include both, so a lb >= b la: y <= x, fl(y) <= fl(x), and
//!   the scalar `<` is false.
//! - `diff >= 4`: Q is k >= 4 steps above P; as above b la - a lb >= (k - 1) s with s
//!   the step above P, and s >= u (P + s/2), so y/x >= 1 + 3u. Two reals that round
//!   to the same normal f32 q differ by at most ulp(q) <= 2u q <= 2u(1 + u) y, so
//!   fl(x) != fl(y); rounding is monotonic, so fl(x) < fl(y): the scalar `<` is true.
//! - Otherwise (0 <= diff <= 3, the quotients within a few 2^-24 of each other) the
//!   lanes are decided by the divisions themselves, as in the scalar code.
//!
//! The argument needs every finite quantity in the normal range of f32, which
//! [`division_free_applies`] guarantees from the data: every value is 0 or has
//! 2^-27 <= |v| < 2^30 (unit-vector features reach 2^-27 only by accident), and
//! there are fewer than 2^12 dimensions. Then every value is a multiple of 2^-50
//! (one ulp at 2^-27), every square and product of two values (and -2 times one) a
//! multiple of 2^-100, and so is every sum the local cost forms from them (squared
//! norms, fused multiply-adds): a multiple of 2^-100 rounds to one again, as long as
//! it is at least 2^-100. So a non-zero local cost (negative sums are set to 0), and
//! with it any non-zero accumulated cost, is at least 2^-100 and a non-zero quotient
//! at least 2^-100 / 2^25, normal; a local cost is below
//! |r|^2 + |s|^2 + 2 |r.s| <= 2^12 4 (2^30)^2 = 2^74 and an
//! accumulated cost (total weight below 2^25) below 2^99, so products stay below
//! 2^124, finite. Costs are then finite and
//! non-negative, or +infinity for unreachable cells, never NaN. The rules above also
//! hold there: a zero product is exact (P = 0 < Q gives "true", correctly), an
//! infinite Q against a finite P gives "true" (finite < inf) and an infinite P
//! "false" (inf < anything is false). An infinite candidate is always "not less",
//! which also settles two infinite ones (diff = 0). Data outside these
//! bounds is computed with the divisions throughout.

use crate::matching::kernel::{Reference, Series};

/// `diff > UNDECIDED_UP_TO` decides "less", `diff < 0` "not less"; as unsigned
/// numbers, `diff > UNDECIDED_UP_TO` is "decided" either way.
pub(super) const UNDECIDED_UP_TO: i32 = 3;

/// Whether the division-free test may decide the comparisons for this data.
pub(super) fn division_free_applies(reference: &Reference, session: Series<'_>) -> bool {
    const SMALLEST: f32 = 1.0 / (1u32 << 27) as f32;
    const LARGEST: f32 = (1u32 << 30) as f32;
    let in_range = |v: &f32| *v == 0.0 || (SMALLEST..LARGEST).contains(&v.abs());
    reference.dims < (1 << 12)
        && reference.by_dim.iter().all(in_range)
        && session.data.iter().all(in_range)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The cross-product rule in scalar form: `Some(a / la < b / lb)` where it
    /// decides.
    pub fn cross_rule(a: f32, la: f32, b: f32, lb: f32) -> Option<bool> {
        let diff = (b * la).to_bits() as i32 - (a * lb).to_bits() as i32;
        if diff > UNDECIDED_UP_TO {
            Some(true)
        } else if diff < 0 {
            Some(false)
        } else {
            None
        }
    }

    /// Near-ties, the hard cases: both quotients within a few ulps of one value q,
    /// plus zeros and infinities, against integer weights below 2^17.
    pub fn near_ties(count: usize, mut seed: u64) -> Vec<[f32; 4]> {
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        (0..count)
            .map(|_| {
                let (r, r2) = (next(), next());
                let la = (2 + r % 100_000) as f32;
                let lb = (2 + (r >> 20) % 100_000) as f32;
                let q = f32::from_bits(0x3000_0000 + (r2 as u32 % 0x1000_0000));
                let near = |l: f32, bits: u64| {
                    f32::from_bits(
                        (q * l)
                            .to_bits()
                            .wrapping_add(bits as u32 % 5)
                            .wrapping_sub(2),
                    )
                };
                let (mut a, mut b) = (near(la, r >> 40), near(lb, r >> 44));
                match r2 >> 60 {
                    0 => a = 0.0,
                    1 => b = 0.0,
                    2 => a = f32::INFINITY,
                    3 => b = f32::INFINITY,
                    4 => (a, b) = (f32::INFINITY, f32::INFINITY),
                    _ => {}
                }
                [a, la, b, lb]
            })
            .collect()
    }

    #[test]
    fn the_rule_applies_only_to_data_within_its_bounds() {
        let applies = |values: &[f32]| {
            let reference = Reference::new(Series::new(values, 1));
            division_free_applies(&reference, Series::new(&[0.5, -3.0], 1))
        };
        assert!(applies(&[0.0, 1.0, -2.5, 1.0 / (1u32 << 27) as f32, 1e9]));
        assert!(!applies(&[0.0, 1.0 / (1u32 << 28) as f32]));
        assert!(!applies(&[2e9]));
        assert!(!applies(&[f32::NAN]));
        assert!(!applies(&[f32::INFINITY]));
    }

    #[test]
    fn the_cross_product_rule_agrees_with_division_wherever_it_decides() {
        let mut undecided = 0;
        for [a, la, b, lb] in near_ties(3_000_000, 0x1234_5678_9abc_def0) {
            let less = a / la < b / lb;
            match cross_rule(a, la, b, lb) {
                Some(rule) => assert_eq!(rule, less, "{a} / {la} < {b} / {lb}"),
                None => undecided += 1,
            }
            if a == f32::INFINITY {
                assert!(!less, "an infinite candidate is never less");
            }
        }
        // On these near-ties about half stay undecided; on real costs well under 1%.
        assert!(undecided < 2_000_000, "{undecided} undecided");
    }
}
