//! Consistency between two takes of the same student: each furi found in both is
//! aligned take against take, and compared as a student is compared with the teacher.

use crate::body::features::{self, FeatureSet};
use crate::compare::against_teacher;
use crate::matching::align;
use crate::read::prepare::PreparedRecording;
use crate::report::{AngleDiff, Report};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TakeConsistency {
    pub name: String,
    pub duration_a_s: f64,
    pub duration_b_s: f64,
    /// Take B minus take A.
    pub duration_diff_s: f64,
    /// RMS over the joint angles and twists, take against take, along the path.
    pub angle_rms_deg: f64,
    /// 0..100, the imitation score's formula applied between the takes.
    pub score: f64,
    pub angles: Vec<AngleDiff>,
}

/// Compares every furi present in both reports (first instance of each).
pub fn compare_takes(
    a: &PreparedRecording,
    ra: &Report,
    b: &PreparedRecording,
    rb: &Report,
) -> Vec<TakeConsistency> {
    let set = FeatureSet::common(&a.body, &b.body);
    let fa = features::compute(&a.body, &set);
    let fb = features::compute(&b.body, &set).resampled(a.body.rate);
    let ratio = b.body.rate.0 / a.body.rate.0;
    let mut out = Vec::new();
    for x in ra.furi.iter().filter(|f| f.present) {
        let Some(y) = rb.furi.iter().find(|f| f.present && f.name == x.name) else {
            continue;
        };
        let ya = ((y.start_frame as f64) / ratio).round() as usize;
        let yb = ((y.end_frame as f64) / ratio).round() as usize;
        let seg_a = fa.slice(x.start_frame..x.end_frame + 1);
        let seg_b = fb.slice(ya..yb + 1);
        let Some(al) = align::align(seg_a.series(), seg_b.series()) else {
            continue;
        };
        let last_b = b.angles.frame_count().saturating_sub(1);
        let path: Vec<(usize, usize)> = al
            .path
            .iter()
            .map(|&(i, j)| {
                (
                    x.start_frame + i,
                    ((((ya + j) as f64) * ratio).round() as usize).min(last_b),
                )
            })
            .collect();
        let angles = against_teacher::angle_differences(&a.angles, &b.angles, &path);
        let score = against_teacher::furi_score(&angles, &a.angles, y.duration_s, x.duration_s);
        let rms = against_teacher::joint_rms(&angles, &a.angles);
        out.push(TakeConsistency {
            name: x.name.clone(),
            duration_a_s: x.duration_s,
            duration_b_s: y.duration_s,
            duration_diff_s: y.duration_s - x.duration_s,
            angle_rms_deg: rms,
            score,
            angles,
        });
    }
    out
}
