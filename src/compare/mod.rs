//! Comparison: a found furi against the teacher's along the warping path (`furi
//! analyze`), two takes of one student against each other (`furi compare`), and
//! found furi against ground truth (`furi eval`).

pub mod comparison;
pub mod consistency;
pub mod evaluation;
pub mod ma;
pub mod quality;
pub mod truth;
