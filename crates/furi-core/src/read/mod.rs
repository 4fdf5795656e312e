//! Reading: a marker file of any supported format into a recording, which labels
//! play the method's marker roles, which axis is vertical, gaps filled, an optional
//! low-pass, and the whole preparation for matching.

pub mod filter;
pub mod gaps;
pub mod marker_set;
pub mod prepare;
pub mod readers;
pub mod vertical;
