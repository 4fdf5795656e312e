//! The teacher's band in the angle traces, with several teacher takes: how wide it is
//! at each trace point (the `±` row under the teacher's), which of the student's
//! points lie outside it (more than [`OUTSIDE_Z`] spreads from the takes' mean), and
//! the angle's `z_rms` for its label.

use crate::report::{AngleTrace, FuriResult, TraceBand};

/// A student point this many spreads from the teacher's mean is outside her band
/// (about 5 % of the teacher's own takes are).
pub const OUTSIDE_Z: f64 = 2.0;

/// Per trace point, how far (degrees) the student may lie from the teacher's mean
/// and stay inside her band: [`OUTSIDE_Z`] spreads, widened for a mean of few takes
/// (a new dance differs from the mean of n takes by sd sqrt(1 + 1/n)); None without
/// a band (one take).
pub fn half_widths(furi: &FuriResult, trace: &AngleTrace) -> Option<Vec<Option<f64>>> {
    let (tb, takes) = trace_band(furi, trace)?;
    Some(
        tb.teacher_sd
            .iter()
            .map(|sd| sd.map(|sd| OUTSIDE_Z * f64::from(sd) * (1.0 + 1.0 / takes).sqrt()))
            .collect(),
    )
}

/// Per trace point, whether the student is outside the band; None without a band
/// (one take) or where either is missing.
pub fn outside(furi: &FuriResult, trace: &AngleTrace) -> Option<Vec<Option<bool>>> {
    let widths = half_widths(furi, trace)?;
    let (tb, _) = trace_band(furi, trace)?;
    let azimuth = trace.name.ends_with("_azim");
    Some(
        trace
            .student
            .iter()
            .zip(tb.teacher_mean.iter().zip(&widths))
            .map(|(s, (m, w))| {
                let (s, m, w) = (f64::from((*s)?), f64::from((*m)?), (*w)?);
                let d = if azimuth {
                    (s - m + 180.0).rem_euclid(360.0) - 180.0
                } else {
                    s - m
                };
                Some(d.abs() > w)
            })
            .collect(),
    )
}

/// The teacher's mean and spread along this trace, and her number of takes.
fn trace_band<'a>(furi: &'a FuriResult, trace: &AngleTrace) -> Option<(&'a TraceBand, f64)> {
    let band = furi.band.as_ref()?;
    let tb = band.trace_band.iter().find(|b| b.name == trace.name)?;
    Some((tb, band.teacher_takes as f64))
}

/// The median of the band's half-widths, for the angle's label.
pub fn median_half_width(widths: &[Option<f64>]) -> Option<f64> {
    let mut w: Vec<f64> = widths
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if w.is_empty() {
        return None;
    }
    let mid = w.len() / 2;
    Some(*w.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// The angle's `z_rms` in the report, with several takes.
pub fn z_rms(furi: &FuriResult, name: &str) -> Option<f64> {
    furi.angles
        .iter()
        .find(|a| a.name == name)
        .and_then(|a| a.band.as_ref())
        .map(|b| b.z_rms)
}
