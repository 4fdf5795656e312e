//! [`Lanes`] as plain arrays, for the tests: the sweep that every instruction set
//! runs, instantiated with any width, pass and fusing, and so checked against the
//! scalar kernel on every CPU (AVX-512's shape included on one without it).

use super::Workspace;
use super::lanes::Lanes;
use super::sweep;
use crate::matching::kernel;

/// `W` lanes, `PASS` session frames per pass, local costs fused up to `FUSED`
/// dimensions.
#[derive(Clone, Copy)]
pub(super) struct Portable<const W: usize, const PASS: usize, const FUSED: usize>;

impl<const W: usize, const PASS: usize, const FUSED: usize> Portable<W, PASS, FUSED> {
    fn each(a: [f32; W], b: [f32; W], f: impl Fn(f32, f32) -> f32) -> [f32; W] {
        std::array::from_fn(|t| f(a[t], b[t]))
    }

    fn test(a: [f32; W], b: [f32; W], f: impl Fn(f32, f32) -> bool) -> [bool; W] {
        std::array::from_fn(|t| f(a[t], b[t]))
    }
}

impl<const W: usize, const PASS: usize, const FUSED: usize> Lanes for Portable<W, PASS, FUSED> {
    const W: usize = W;
    const PASS: usize = PASS;
    const FUSED_DIMS: usize = FUSED;

    type V = [f32; W];
    type Mask = [bool; W];

    fn splat(self, x: f32) -> [f32; W] {
        [x; W]
    }
    fn lane_numbers(self) -> [f32; W] {
        std::array::from_fn(|t| t as f32)
    }
    fn load(self, from: &[f32], at: usize) -> [f32; W] {
        std::array::from_fn(|t| from[at..at + W][t])
    }
    fn store(self, to: &mut [f32], at: usize, v: [f32; W]) {
        to[at..at + W].copy_from_slice(&v);
    }
    fn add(self, a: [f32; W], b: [f32; W]) -> [f32; W] {
        Self::each(a, b, |a, b| a + b)
    }
    fn sub(self, a: [f32; W], b: [f32; W]) -> [f32; W] {
        Self::each(a, b, |a, b| a - b)
    }
    fn mul(self, a: [f32; W], b: [f32; W]) -> [f32; W] {
        Self::each(a, b, |a, b| a * b)
    }
    fn mul_add(self, a: [f32; W], b: [f32; W], c: [f32; W]) -> [f32; W] {
        std::array::from_fn(|t| a[t].mul_add(b[t], c[t]))
    }
    fn min(self, a: [f32; W], b: [f32; W]) -> [f32; W] {
        Self::each(a, b, |a, b| if a < b { a } else { b })
    }
    fn clamp_cancellation(self, v: [f32; W]) -> [f32; W] {
        v.map(kernel::clamp_cancellation)
    }
    fn shift1(self, cur: [f32; W], before: [f32; W]) -> [f32; W] {
        std::array::from_fn(|t| if t == 0 { before[W - 1] } else { cur[t - 1] })
    }
    fn shift2(self, cur: [f32; W], before: [f32; W]) -> [f32; W] {
        std::array::from_fn(|t| if t < 2 { before[W - 2 + t] } else { cur[t - 2] })
    }
    fn eq(self, a: [f32; W], b: [f32; W]) -> [bool; W] {
        Self::test(a, b, |a, b| a == b)
    }
    fn lt(self, a: [f32; W], b: [f32; W]) -> [bool; W] {
        Self::test(a, b, |a, b| a < b)
    }
    fn and(self, a: [bool; W], b: [bool; W]) -> [bool; W] {
        std::array::from_fn(|t| a[t] && b[t])
    }
    fn or(self, a: [bool; W], b: [bool; W]) -> [bool; W] {
        std::array::from_fn(|t| a[t] || b[t])
    }
    fn bits(self, m: [bool; W]) -> u32 {
        (0..W).filter(|&t| m[t]).map(|t| 1 << t).sum()
    }
    fn select(self, m: [bool; W], keep: [f32; W], take: [f32; W]) -> [f32; W] {
        std::array::from_fn(|t| if m[t] { take[t] } else { keep[t] })
    }
    fn exact_less(self, a: [f32; W], la: [f32; W], b: [f32; W], lb: [f32; W]) -> [bool; W] {
        std::array::from_fn(|t| {
            kernel::normalised_less(a[t], f64::from(la[t]), b[t], f64::from(lb[t]))
        })
    }

    fn columns<const F: usize, const D: usize, const TILED: bool>(
        self,
        ws: &mut Workspace,
        queries: &[f32],
        first: usize,
        ends: &mut [(f32, f32)],
        frame: usize,
    ) {
        sweep::columns::<Self, F, D, TILED>(self, ws, queries, first, ends, frame);
    }
    fn tile<const F: usize, const B: usize>(self, ws: &mut Workspace, queries: &[f32]) {
        sweep::tile_rows::<Self, F, B>(self, ws, queries);
    }
}
