//! The angle traces of a furi: per angle, the student's values and the teacher's at
//! the aligned points of the warping path, on the furi's aligned time axis, the
//! angles that differ most first, each titled with its mean |Δ|.
//!
//! Azimuths are unwrapped along the trace (a steady direction near the back would
//! otherwise jump between +180 and -180), the teacher's drawn within half a turn of
//! the student's, at the wrapped difference the mean |Δ| is made of; where the direction is within 10° of vertical its azimuth means
//! nothing and is left out of the line, and an azimuth that is mostly so is ranked
//! after every other angle (its mean |Δ| says nothing either).

use super::chart::{Chart, Layer, Series, XLabels};
use super::scale::{Span, aligned_seconds, follow, unwrap_degrees};
use super::{STUDENT, TEACHER};
use crate::angles::{self, AngleKind};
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

/// The angle figures of a furi, the largest mean |Δ| first (angles the report has no
/// difference for, and near-vertical azimuths, last, in trace order).
pub fn angle_figures(furi: &FuriResult, rate_hz: f64) -> Vec<AngleFigure> {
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
            let shown = student.iter().filter(|v| v.is_some()).count();
            let ranked = 2 * shown >= student.len() || kind_of(&trace.name) != AngleKind::Azimuth;
            let title = match mean {
                Some(m) if ranked => format!("{} · mean |Δ| {m:.1}°", trace.name),
                Some(m) => format!("{} · mean |Δ| {m:.1}° · near vertical", trace.name),
                None => trace.name.clone(),
            };
            let mut chart = Chart::new(title, SIZE, span)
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
        let key = |f: &AngleFigure| f.mean_abs_diff_deg.filter(|m| m.is_finite() && f.ranked);
        match (key(a), key(b)) {
            (Some(x), Some(y)) => y.total_cmp(&x),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        }
    });
    figures
}
