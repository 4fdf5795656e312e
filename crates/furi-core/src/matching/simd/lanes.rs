//! The vector operations the sweep is written over, one implementation per
//! instruction set (as memchr writes its searches once over a `Vector` trait).
//!
//! A value of an implementing type is the proof that the CPU can run its
//! instructions: each instruction set's type is made only by a constructor that
//! checks the CPU, so the methods are safe to call and the `unsafe` of the
//! intrinsics stays inside them, each block one instruction or one load or store
//! (bounds-checked, or unchecked for the sweep's loops, whose bounds are checked
//! once per call). The methods are `#[inline(always)]`, and the sweep is compiled
//! once per instruction set inside that set's `#[target_feature]` entry points
//! ([`Lanes::columns`], [`Lanes::tile`]), where the intrinsics inline.

use super::Workspace;

/// `W` lanes of f32 and a mask of `W` flags; see the module doc.
pub(super) trait Lanes: Copy {
    /// Floats per vector: 4, 8 or 16 (a divisor of [`super::MAX_LANES`]).
    const W: usize;
    /// Session frames whose columns share one pass over the reference, 1 or 2.
    const PASS: usize;
    /// Up to this many dimensions the local costs are computed inside the
    /// recurrence's loop; above, first into the workspace's tile.
    const FUSED_DIMS: usize;

    type V: Copy;
    type Mask: Copy;

    /// Every lane `x`.
    fn splat(self, x: f32) -> Self::V;
    /// Lane t is t.
    fn lane_numbers(self) -> Self::V;
    /// `from[at..at + W]`; panics where that is out of bounds.
    fn load(self, from: &[f32], at: usize) -> Self::V;
    /// Into `to[at..at + W]`; panics where that is out of bounds.
    fn store(self, to: &mut [f32], at: usize, v: Self::V);
    /// [`Lanes::load`] without the bounds check, for the sweep's loops, which check
    /// their slices' lengths once per call instead of at every load (the checks cost
    /// about a fifth of the time at D = 3, measured on AVX2). The default is the
    /// checked load, which the portable lanes keep: the tests then check every index
    /// the sweep reads.
    ///
    /// # Safety
    ///
    /// `at + W <= from.len()`.
    #[inline(always)]
    unsafe fn load_unchecked(self, from: &[f32], at: usize) -> Self::V {
        self.load(from, at)
    }
    /// [`Lanes::store`] without the bounds check; see [`Lanes::load_unchecked`].
    ///
    /// # Safety
    ///
    /// `at + W <= to.len()`.
    #[inline(always)]
    unsafe fn store_unchecked(self, to: &mut [f32], at: usize, v: Self::V) {
        self.store(to, at, v)
    }
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a b + c`, rounded once (the scalar's `mul_add`).
    fn mul_add(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `if a < b { a } else { b }` in every lane: the rule's "replace if less" (a
    /// NaN in `a` never replaces `b`; one in `b` is kept).
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    /// The scalar `clamp_cancellation` in every lane: 0 where 0 > x, else x (NaN
    /// kept).
    fn clamp_cancellation(self, v: Self::V) -> Self::V;
    /// `cur` moved up one lane, lane 0 taken from the last lane of `before`.
    fn shift1(self, cur: Self::V, before: Self::V) -> Self::V;
    /// `cur` moved up two lanes, lanes 0 and 1 the last two of `before`.
    fn shift2(self, cur: Self::V, before: Self::V) -> Self::V;
    /// `a == b`, false where either is NaN.
    fn eq(self, a: Self::V, b: Self::V) -> Self::Mask;
    /// `a < b`, false where either is NaN.
    fn lt(self, a: Self::V, b: Self::V) -> Self::Mask;
    fn and(self, a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(self, a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Lane t's flag as bit t.
    fn bits(self, m: Self::Mask) -> u32;
    /// `take` where `m` is set, `keep` elsewhere.
    fn select(self, m: Self::Mask, keep: Self::V, take: Self::V) -> Self::V;
    /// `kernel::normalised_less(a, la, b, lb)` in every lane: costs and weights
    /// widened to f64 (exactly), the products exact, compared.
    fn exact_less(self, a: Self::V, la: Self::V, b: Self::V, lb: Self::V) -> Self::Mask;

    /// [`super::sweep::columns`] compiled for this instruction set.
    fn columns<const F: usize, const D: usize, const TILED: bool>(
        self,
        ws: &mut Workspace,
        queries: &[f32],
        first: usize,
        ends: &mut [(f32, f32)],
        frame: usize,
    );
    /// [`super::sweep::tile_rows`] compiled for this instruction set.
    fn tile<const F: usize, const B: usize>(self, ws: &mut Workspace, queries: &[f32]);
}

/// The methods of [`Lanes`] that are one intrinsic each, for an instruction set
/// whose values prove its features: `name(args) -> type = call;`.
macro_rules! one_instruction_each {
    ($($name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $call:expr;)*) => {
        $(
            #[inline(always)]
            fn $name(self, $($arg: $ty),*) -> $ret {
                // SAFETY: a value of this type exists only where its constructor
                // found on this CPU the features that the intrinsic needs.
                unsafe { $call }
            }
        )*
    };
}

/// [`Lanes::load`] and [`Lanes::store`] by the instruction set's unaligned load
/// and store of `W` floats, after the bounds check, and their unchecked forms
/// (checked in debug builds).
macro_rules! load_and_store {
    ($load:path, $store:path) => {
        #[inline(always)]
        fn load(self, from: &[f32], at: usize) -> Self::V {
            let from = &from[at..at + Self::W];
            // SAFETY: `from` holds the W floats read, and a value of this type
            // exists only where its constructor found the instruction's features.
            unsafe { $load(from.as_ptr()) }
        }
        #[inline(always)]
        fn store(self, to: &mut [f32], at: usize, v: Self::V) {
            let to = &mut to[at..at + Self::W];
            // SAFETY: `to` holds the W floats written; the features as in `load`.
            unsafe { $store(to.as_mut_ptr(), v) }
        }
        #[inline(always)]
        unsafe fn load_unchecked(self, from: &[f32], at: usize) -> Self::V {
            debug_assert!(at <= from.len() && from.len() - at >= Self::W);
            // SAFETY: the caller promises `at + W <= from.len()`; the features as in
            // `load`.
            unsafe { $load(from.as_ptr().add(at)) }
        }
        #[inline(always)]
        unsafe fn store_unchecked(self, to: &mut [f32], at: usize, v: Self::V) {
            debug_assert!(at <= to.len() && to.len() - at >= Self::W);
            // SAFETY: the caller promises `at + W <= to.len()`; the features as in
            // `load`.
            unsafe { $store(to.as_mut_ptr().add(at), v) }
        }
    };
}

/// [`Lanes::columns`] and [`Lanes::tile`] compiled with the instruction set's
/// target features (`$features`), out of line so that each instance is a function
/// of its own as the sweep was measured.
macro_rules! entry_points {
    ($features:literal) => {
        #[inline(always)]
        fn columns<const F: usize, const D: usize, const TILED: bool>(
            self,
            ws: &mut Workspace,
            queries: &[f32],
            first: usize,
            ends: &mut [(f32, f32)],
            frame: usize,
        ) {
            #[target_feature(enable = $features)]
            #[inline(never)]
            fn featured<I: Lanes, const F: usize, const D: usize, const TILED: bool>(
                isa: I,
                ws: &mut Workspace,
                queries: &[f32],
                first: usize,
                ends: &mut [(f32, f32)],
                frame: usize,
            ) {
                sweep::columns::<I, F, D, TILED>(isa, ws, queries, first, ends, frame);
            }
            // SAFETY: a value of this type exists only where its constructor found
            // the features on this CPU.
            unsafe { featured::<Self, F, D, TILED>(self, ws, queries, first, ends, frame) }
        }

        #[inline(always)]
        fn tile<const F: usize, const B: usize>(self, ws: &mut Workspace, queries: &[f32]) {
            #[target_feature(enable = $features)]
            #[inline(never)]
            fn featured<I: Lanes, const F: usize, const B: usize>(
                isa: I,
                ws: &mut Workspace,
                queries: &[f32],
            ) {
                sweep::tile_rows::<I, F, B>(isa, ws, queries);
            }
            // SAFETY: as in `columns`.
            unsafe { featured::<Self, F, B>(self, ws, queries) }
        }
    };
}

#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
pub(super) use {entry_points, load_and_store, one_instruction_each};
