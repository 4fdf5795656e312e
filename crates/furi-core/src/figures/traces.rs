//! The angle traces of a furi: per angle, the student's values and the teacher's at
//! the aligned points of the warping path, on the furi's aligned time axis, the
//! angles that differ most first, each titled with its mean |Δ|.
//!
//! Azimuths are unwrapped along the trace (a steady direction near the back would
//! otherwise jump between +180 and -180), the teacher's drawn within half a turn of
//! the student's, at the wrapped difference the mean |Δ| is made of; where the direction is within 10° of vertical its azimuth means
//! nothing and is left out of the line, and an azimuth that is mostly so for the
//! student or the teacher is ranked after every other angle (its mean |Δ| says
//! nothing either).

use super::chart::{Chart, Layer, Series, XLabels};
use super::scale::{Span, aligned_seconds, follow, unwrap_degrees};
use super::{STUDENT, TEACHER};
use crate::body::angles::{self, AngleKind};
use crate::report::{AngleTrace, FuriResult};

pub const SIZE: (u32, u32) = (320, 170);
/// The least height of an angle's range, degrees.
pub const MIN_RANGE_DEG: f64 = 10.0;
/// An elevation beyond this (degrees) leaves the azimuth undefined in practice.
pub const NEAR_VERTICAL_DEG: f64 = 80.0;

/// One angle's figure, before it is drawn.
#[derive(Clone, Debug)]
pub struct AngleFigure {
    pub name: String,
    pub mean_abs_diff_deg: Option<f64>,
    /// Whether its mean |Δ| ranks it: false for an azimuth of a direction that is
    /// near vertical for most of the furi.
    pub ranked: bool,
    pub chart: Chart,
}

fn kind_of(name: &str) -> AngleKind {
    angles::all()
        .iter()
        .find(|d| d.name == name)
        .map_or(AngleKind::Between, |d| d.kind)
}

fn degrees(values: &[Option<f32>]) -> Vec<Option<f64>> {
    values
        .iter()
        .map(|v| v.map(f64::from).filter(|v| v.is_finite()))
        .collect()
}

/// Leaves out the points where the direction is near vertical.
fn without_vertical(values: &mut [Option<f64>], elevation: Option<&[Option<f32>]>) {
    let Some(elevation) = elevation else {
        return;
    };
    for (v, e) in values.iter_mut().zip(elevation) {
        if e.is_some_and(|e| f64::from(e).abs() > NEAR_VERTICAL_DEG) {
            *v = None;
        }
    }
}

/// The student's and the teacher's values of one trace as drawn: azimuths unwrapped,
/// the teacher's against the student's.
pub fn drawn_values(trace: &AngleTrace, furi: &FuriResult) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
    let mut student = degrees(&trace.student);
    let mut teacher = degrees(&trace.teacher);
    if kind_of(&trace.name) == AngleKind::Azimuth {
        let elevation = furi
            .traces
            .iter()
            .find(|t| trace.name.strip_suffix("_azim") == t.name.strip_suffix("_elev"));
        without_vertical(&mut student, elevation.map(|t| t.student.as_slice()));
        without_vertical(&mut teacher, elevation.map(|t| t.teacher.as_slice()));
        student = unwrap_degrees(&student);
        teacher = follow(&student, &teacher);
    }
    (student, teacher)
}

/// The angle figures of a furi, the largest difference first ([`difference_rank`]:
/// mean |Δ|, or z with several teacher takes; angles the report has no difference
/// for, and near-vertical azimuths, last, in trace order).
pub(crate) fn angle_figures(furi: &FuriResult, rate_hz: f64) -> Vec<AngleFigure> {
    let x = aligned_seconds(furi, rate_hz);
    let span = Span::new(0.0, furi.duration_s.max(1e-3));
    let mut figures: Vec<AngleFigure> = furi
        .traces
        .iter()
        .filter(|t| t.student.len() == x.len())
        .map(|trace| {
            let mean = furi
                .angles
                .iter()
                .find(|a| a.name == trace.name)
                .map(|a| a.mean_abs_diff_deg);
            let (student, teacher) = drawn_values(trace, furi);
            let ranked = ranked(&trace.name, &student, &teacher);
            let z = furi
                .angles
                .iter()
                .find(|a| a.name == trace.name)
                .and_then(|a| a.band.as_ref())
                .map_or(String::new(), |b| format!(" · z {:.1}", b.z_rms));
            let title = match mean {
                Some(m) if ranked => format!("{} · mean |Δ| {m:.1}°{z}", trace.name),
                Some(m) => format!("{} · mean |Δ| {m:.1}° · near vertical", trace.name),
                None => trace.name.clone(),
            };
            let mut chart = Chart::new(title, SIZE, span);
            // With several teacher takes, her band behind her line.
            if let Some(band) = super::band::layer(furi, trace, &x, (&student, &teacher)) {
                chart = chart.layer(band);
            }
            let mut chart = chart
                .layer(Layer::Line {
                    series: Series::new(x.clone(), teacher),
                    stroke: TEACHER,
                })
                .layer(Layer::Line {
                    series: Series::new(x.clone(), student),
                    stroke: STUDENT,
                });
            chart.min_y_width = MIN_RANGE_DEG;
            chart.x_desc = "s".into();
            chart.y_desc = "deg".into();
            chart.x_labels = XLabels::Numbers(1);
            chart.legend = true;
            AngleFigure {
                name: trace.name.clone(),
                mean_abs_diff_deg: mean,
                ranked,
                chart,
            }
        })
        .collect();
    // Stable: equal differences keep the trace order.
    figures.sort_by(|a, b| {
        let key = |f: &AngleFigure| difference_rank(furi, &f.name).filter(|_| f.ranked);
        larger_first(key(a), key(b))
    });
    figures
}

/// What ranks an angle among the furi's: with several teacher takes, how many of
/// her spreads the student is off (its `z_rms`: a 6 deg difference where the teacher
/// agrees within 2 deg ranks above one where she spreads over 10), else its mean |Δ|.
fn difference_rank(furi: &FuriResult, name: &str) -> Option<f64> {
    let angle = furi.angles.iter().find(|a| a.name == name)?;
    let value = if furi.band.is_some() {
        angle.band.as_ref()?.z_rms
    } else {
        angle.mean_abs_diff_deg
    };
    value.is_finite().then_some(value)
}

/// Whether an angle's mean |Δ| ranks it: an azimuth only where both directions, as
/// drawn, are defined over most of the furi (elsewhere it is near vertical and its
/// difference says nothing).
pub fn ranked(name: &str, student: &[Option<f64>], teacher: &[Option<f64>]) -> bool {
    let shown = |v: &[Option<f64>]| v.iter().filter(|v| v.is_some()).count();
    kind_of(name) != AngleKind::Azimuth || 2 * shown(student).min(shown(teacher)) >= student.len()
}

/// The furi's traces by index, the largest difference first ([`difference_rank`]);
/// angles the report has no difference for and near-vertical azimuths last, in trace
/// order.
pub fn worst_first(furi: &FuriResult) -> Vec<usize> {
    let keys: Vec<Option<f64>> = furi
        .traces
        .iter()
        .map(|trace| {
            let (student, teacher) = drawn_values(trace, furi);
            difference_rank(furi, &trace.name).filter(|_| ranked(&trace.name, &student, &teacher))
        })
        .collect();
    let mut order: Vec<usize> = (0..furi.traces.len()).collect();
    order.sort_by(|&a, &b| larger_first(keys[a], keys[b]));
    order
}

/// Larger first, and what has no value after everything that has.
fn larger_first(a: Option<f64>, b: Option<f64>) -> std::cmp::Ordering {
    match (a, b) {
        (Some(x), Some(y)) => y.total_cmp(&x),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn furi(traces: serde_json::Value, angles: serde_json::Value, n: usize) -> FuriResult {
        let frames: Vec<[usize; 2]> = (0..n).map(|i| [60 + i, i]).collect();
        serde_json::from_value(serde_json::json!({
            "name": "f", "present": true, "confidence": 1.0, "start_s": 1.0, "end_s": 2.0,
            "duration_s": 1.0, "teacher_duration_s": 1.0, "duration_diff_s": 0.0,
            "duration_diff_pct": 0.0, "cost": 0.0, "start_frame": 60, "end_frame": 120,
            "score": 50.0, "angles": angles, "chains": [], "tempo_pct": [],
            "traces": traces, "aligned_frames": frames,
        }))
        .unwrap()
    }

    fn diff(name: &str, d: f64) -> serde_json::Value {
        serde_json::json!({"name": name, "mean_abs_diff_deg": d, "rms_diff_deg": d, "mean_diff_deg": d})
    }

    #[test]
    fn the_most_different_angle_comes_first_and_a_vertical_azimuth_last() {
        let n = 4;
        let f = furi(
            serde_json::json!([
                {"name": "r_elbow", "student": [90.0, 91.0, 92.0, 93.0], "teacher": [88.0, 89.0, 90.0, 91.0]},
                {"name": "l_elbow", "student": [90.0, 91.0, 92.0, 93.0], "teacher": [80.0, 80.0, 80.0, 80.0]},
                {"name": "spine_elev", "student": [85.0, 86.0, 87.0, 85.0], "teacher": [70.0, 70.0, 70.0, 70.0]},
                {"name": "spine_azim", "student": [10.0, 50.0, -70.0, 30.0], "teacher": [0.0, 0.0, 0.0, 0.0]},
            ]),
            serde_json::json!([
                diff("r_elbow", 2.0),
                diff("l_elbow", 11.5),
                diff("spine_elev", 15.0),
                diff("spine_azim", 40.0)
            ]),
            n,
        );
        let names: Vec<String> = angle_figures(&f, 60.0)
            .into_iter()
            .map(|a| a.name)
            .collect();
        assert_eq!(names, ["spine_elev", "l_elbow", "r_elbow", "spine_azim"]);
        // The near-vertical azimuth is drawn without its points.
        let spine = f.traces.iter().find(|t| t.name == "spine_azim").unwrap();
        let (student, teacher) = drawn_values(spine, &f);
        assert_eq!(student, [None, None, None, None]);
        assert_eq!(teacher, [Some(0.0), Some(0.0), Some(0.0), Some(0.0)]);
    }

    #[test]
    fn with_several_teacher_takes_the_angle_furthest_outside_her_band_comes_first() {
        let traces = serde_json::json!([
            {"name": "r_elbow", "student": [90.0, 91.0], "teacher": [80.0, 81.0]},
            {"name": "l_elbow", "student": [90.0, 91.0], "teacher": [85.0, 86.0]},
        ]);
        let with_z = |name: &str, d: f64, z: f64| {
            let mut a = diff(name, d);
            a["teacher_sd_deg"] = (d / z).into();
            a["z"] = z.into();
            a["z_rms"] = z.into();
            a
        };
        let mut f = furi(
            traces,
            serde_json::json!([with_z("r_elbow", 10.0, 1.0), with_z("l_elbow", 5.0, 3.0)]),
            2,
        );
        let names = |f: &FuriResult| -> Vec<String> {
            worst_first(f)
                .into_iter()
                .map(|i| f.traces[i].name.clone())
                .collect()
        };
        // One take: by mean |Δ|.
        assert_eq!(names(&f), ["r_elbow", "l_elbow"]);
        f.band = Some(crate::report::FuriBand {
            teacher_takes: 3,
            teacher_durations_s: vec![1.0; 3],
            teacher_duration_mean_s: 1.0,
            teacher_duration_sd_s: 0.05,
            duration_z: 0.0,
            within_teacher_range: true,
            chains_z: Vec::new(),
            teacher_tempo_sd_pct: Vec::new(),
            tempo_z: Vec::new(),
            trace_band: Vec::new(),
        });
        // 5 deg where the teacher agrees within 1.7 ranks above 10 where she spreads 10.
        assert_eq!(names(&f), ["l_elbow", "r_elbow"]);
        let figures: Vec<String> = angle_figures(&f, 60.0)
            .into_iter()
            .map(|a| a.name)
            .collect();
        assert_eq!(figures, ["l_elbow", "r_elbow"]);
    }

    #[test]
    fn an_azimuth_near_the_back_is_drawn_continuous_with_the_teacher_beside_it() {
        let f = furi(
            serde_json::json!([
                {"name": "head_azim", "student": [175.0, 179.0, -177.0, -173.0], "teacher": [-178.0, 178.0, 176.0, -179.0]},
            ]),
            serde_json::json!([diff("head_azim", 6.0)]),
            4,
        );
        let (student, teacher) = drawn_values(&f.traces[0], &f);
        assert_eq!(
            student,
            [Some(175.0), Some(179.0), Some(183.0), Some(187.0)]
        );
        assert_eq!(
            teacher,
            [Some(182.0), Some(178.0), Some(176.0), Some(181.0)]
        );
        // On the aligned time axis: the student's seconds from the furi's start.
        let figure = &angle_figures(&f, 60.0)[0];
        let Layer::Line { series, .. } = &figure.chart.layers[1] else {
            panic!("the student's line is the second layer")
        };
        for (i, x) in series.x.iter().enumerate() {
            assert!((x - i as f64 / 60.0).abs() < 1e-12, "{:?}", series.x);
        }
    }
}
