//! Matching the teacher's furi against a student's session: the one-pass
//! subsequence kernel, the joint placement of a whole story, boundary refinement
//! (movement profile, pass through the pose, pose trajectory) and the full
//! alignment of one furi.

pub mod align;
pub mod anchored;
pub mod barycenter;
pub mod boundary;
pub mod confidence;
pub mod edges;
pub mod kernel;
pub mod pass;
pub mod placement;
pub mod simd;
pub mod trajectory;
pub(crate) mod valley;

pub use kernel::{EndMatch, Reference, Series};

/// The kernel for this machine: the fastest path the CPU runs (detected once), with
/// the scalar kernel's numbers to the bit.
pub fn subsequence(reference: &Reference, session: Series<'_>) -> Vec<EndMatch> {
    simd::subsequence_with(simd::best_path(), reference, session)
}
