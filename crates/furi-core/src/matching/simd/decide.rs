//! How the vector paths decide the scalar kernel's comparison of two normalised
//! costs, [`normalised_less`](crate::matching::kernel::normalised_less): `a / la <
//! b / lb` for costs a, b and positive integer path weights la, lb, exactly.
//!
//! 1. **The same start.** The three candidates of a cell whose paths start at the
//!    same session frame have the same weight, and the exact comparison is `a < b`.
//!    Then the choice is a minimum: `min(x, y)` as the vector instructions define it,
//!    `x < y ? x : y`, is the rule's "replace if less" (a NaN never replaces, and is
//!    replaced by nothing). Most blocks of cells are such, once the paths into a
//!    stretch of the reference have merged (measured: 68 % to 85 % of all the blocks
//!    of 16 cells on the benchmark's walks, 74 % on the features of the 3-minute
//!    workload that `furi bench-workload` writes).
//! 2. **Rounded cross products.** Otherwise take `P = fl(a lb)` and `Q = fl(b la)`,
//!    each rounded once to f32. Rounding is monotonic, so `a lb >= b la` gives
//!    `P >= Q`: hence `P < Q` proves "less", and likewise `P > Q` proves "not less".
//!    If either is NaN, so is a cost, and the rule's answer is "not less", as the
//!    compare's. This holds for every value (overflow to infinity, underflow and
//!    zeros included), as long as the weights are exact integers in f32, which
//!    `vector_paths_apply` guarantees.
//! 3. **Equal products.** Where `P == Q` the rounding may have hidden the order;
//!    those blocks are decided by the rule itself, in f64, lane by lane in vector
//!    form: an f32 converts to f64 exactly and the products are exact there, so the
//!    answer is the scalar's bit for bit.

#[cfg(test)]
pub(super) mod tests {
    use crate::matching::kernel::normalised_less;

    /// The cross-product test in scalar form: `Some(a / la < b / lb)` where it
    /// decides.
    pub(crate) fn cross_rule(a: f32, la: f32, b: f32, lb: f32) -> Option<bool> {
        let (p, q) = (a * lb, b * la);
        if p == q { None } else { Some(p < q) }
    }

    /// The rule itself, for tests taking weights as f32.
    pub(crate) fn exact_rule(a: f32, la: f32, b: f32, lb: f32) -> bool {
        normalised_less(a, f64::from(la), b, f64::from(lb))
    }

    /// Near-ties, the hard cases: both quotients within a few ulps of one value q,
    /// plus zeros, infinities and NaN, against integer weights below 2^17 (equal
    /// ones among them).
    pub(crate) fn near_ties(count: usize, mut seed: u64) -> Vec<[f32; 4]> {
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
                let lb = if r2 >> 56 & 7 == 0 {
                    la
                } else {
                    (2 + (r >> 20) % 100_000) as f32
                };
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
                    5 => a = f32::NAN,
                    6 => b = a,
                    _ => {}
                }
                [a, la, b, lb]
            })
            .collect()
    }

    #[test]
    fn the_cross_product_test_agrees_with_the_rule_wherever_it_decides() {
        let mut open = 0;
        for [a, la, b, lb] in near_ties(3_000_000, 0x1234_5678_9abc_def0) {
            let less = exact_rule(a, la, b, lb);
            match cross_rule(a, la, b, lb) {
                Some(test) => assert_eq!(test, less, "{a} / {la} < {b} / {lb}"),
                None => open += 1,
            }
            if a == f32::INFINITY || a.is_nan() {
                assert!(!less, "an infinite or missing candidate is never less");
            }
        }
        // These are all near-ties; on real costs equal products are rare.
        assert!(open < 1_500_000, "{open} open");
    }

    #[test]
    fn with_equal_weights_the_rule_compares_costs() {
        for [a, la, b, _] in near_ties(1_000_000, 99) {
            assert_eq!(exact_rule(a, la, b, la), a < b, "{a} / {la} < {b} / {la}");
        }
    }

    #[test]
    fn the_rule_is_exact_where_rounded_quotients_tie() {
        // Two neighbouring floats whose thirds round to the same f32.
        let (a, b) = (0..1000)
            .map(|k| f32::from_bits(1.9f32.to_bits() + k))
            .map(|a| (a, f32::from_bits(a.to_bits() + 1)))
            .find(|(a, b)| a / 3.0 == b / 3.0)
            .expect("a pair whose quotients tie");
        assert!(exact_rule(a, 3.0, b, 3.0));
        assert!(!exact_rule(b, 3.0, a, 3.0));
        // 2/4 and 3/6 are the same real number: neither is less.
        assert!(!exact_rule(2.0, 4.0, 3.0, 6.0) && !exact_rule(3.0, 6.0, 2.0, 4.0));
    }
}
