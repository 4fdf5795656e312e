//! The teacher's band behind an angle's traces on the page, with several teacher
//! takes: the takes' mean plus and minus two spreads (as widened for the mean's own
//! uncertainty), the range in which the student is "inside the teacher's variation"
//! (the TUI marks the student's points outside it).

use super::TEACHER;
use super::chart::Layer;
use super::scale::follow;
use crate::body::angles::{self, AngleKind};
use crate::report::{AngleTrace, FuriResult};

/// Spreads either side of the teacher's mean the band covers.
pub const BAND_Z: f64 = 2.0;
const OPACITY: f64 = 0.18;

/// The band layer of one trace, None with one take. `student` and `teacher` are the
/// values as drawn (azimuths unwrapped, near vertical left out): an azimuth's band
/// follows the student's, and is left out where the teacher's line is.
pub fn layer(
    furi: &FuriResult,
    trace: &AngleTrace,
    x: &[f64],
    (student, teacher): (&[Option<f64>], &[Option<f64>]),
) -> Option<Layer> {
    let band = furi.band.as_ref()?;
    let tb = band.trace_band.iter().find(|b| b.name == trace.name)?;
    if tb.teacher_mean.len() != x.len() {
        return None;
    }
    let widen = BAND_Z * (1.0 + 1.0 / band.teacher_takes as f64).sqrt();
    let mut mean: Vec<Option<f64>> = tb.teacher_mean.iter().map(|v| v.map(f64::from)).collect();
    let azimuth = angles::all()
        .iter()
        .any(|d| d.name == trace.name && d.kind == AngleKind::Azimuth);
    if azimuth {
        mean = follow(student, &mean);
    }
    let half: Vec<Option<f64>> = tb
        .teacher_sd
        .iter()
        .map(|s| s.map(|s| f64::from(s) * widen))
        .collect();
    let edge = |sign: f64| -> Vec<Option<f64>> {
        mean.iter()
            .zip(&half)
            .zip(teacher)
            .map(|((m, h), t)| {
                t.as_ref()?;
                Some(m.as_ref()? + sign * h.as_ref()?)
            })
            .collect()
    };
    Some(Layer::Band {
        x: x.to_vec(),
        lower: edge(-1.0),
        upper: edge(1.0),
        colour: TEACHER.colour,
        opacity: OPACITY,
    })
}
