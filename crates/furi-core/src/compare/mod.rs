//! Comparison: a found furi against the teacher's along the warping path (`furi
//! analyze`: [`against_teacher`]), two takes of one student against each other
//! (`furi compare`: [`between_takes`]), and found furi against ground truth (`furi
//! eval`: [`evaluation`]).

pub mod against_teacher;
pub mod band;
pub mod between_takes;
pub mod evaluation;
pub mod ma;
pub mod quality;
pub mod truth;
