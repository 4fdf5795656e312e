//! The teacher's band in the angle traces, with several teacher takes: which of the
//! student's trace points lie outside it (more than [`OUTSIDE_Z`] spreads from the
//! takes' mean), and the angle's `z_rms` for its label.

use crate::report::{AngleTrace, FuriResult};

/// A student point this many spreads from the teacher's mean is outside her band
/// (about 5 % of the teacher's own takes are).
pub const OUTSIDE_Z: f64 = 2.0;

/// Per trace point, whether the student is outside the band; None without a band
/// (one take) or where either is missing.
pub fn outside(furi: &FuriResult, trace: &AngleTrace) -> Option<Vec<Option<bool>>> {
    let band = furi.band.as_ref()?;
    let takes = band.teacher_takes as f64;
    let tb = band.trace_band.iter().find(|b| b.name == trace.name)?;
    let azimuth = trace.name.ends_with("_azim");
    Some(
        trace
            .student
            .iter()
            .zip(tb.teacher_mean.iter().zip(&tb.teacher_sd))
            .map(|(s, (m, sd))| {
                let (s, m, sd) = (f64::from((*s)?), f64::from((*m)?), f64::from((*sd)?));
                let d = if azimuth {
                    (s - m + 180.0).rem_euclid(360.0) - 180.0
                } else {
                    s - m
                };
                Some(d.abs() > OUTSIDE_Z * sd * (1.0 + 1.0 / takes).sqrt())
            })
            .collect(),
    )
}

/// The angle's `z_rms` in the report, with several takes.
pub fn z_rms(furi: &FuriResult, name: &str) -> Option<f64> {
    furi.angles
        .iter()
        .find(|a| a.name == name)
        .and_then(|a| a.band.as_ref())
        .map(|b| b.z_rms)
}
