//! The tempo curve of a furi: the student's tempo relative to the teacher's along
//! the furi (percent, above zero faster), on the furi's aligned time axis.
//!
//! Built as layers so that the teacher's tolerance band and the holds can be laid
//! under the curve ([`tempo_chart`] gives the chart before it is drawn).

use super::chart::{Chart, Drawn, Layer, Series};
use super::scale::{Span, tempo_seconds};
use super::{FigureError, INK, MUTED};
use crate::report::FuriResult;

pub const SIZE: (u32, u32) = (460, 200);

/// The chart of a furi's tempo curve; None when the report has no curve for it.
pub(crate) fn tempo_chart(furi: &FuriResult) -> Option<Chart> {
    if furi.tempo_pct.is_empty() {
        return None;
    }
    let x = tempo_seconds(furi);
    let y: Vec<Option<f64>> = furi
        .tempo_pct
        .iter()
        .map(|v| Some(*v).filter(|v| v.is_finite()))
        .collect();
    let range = Span::of(y.iter().flatten().copied())
        .unwrap_or(Span::new(-10.0, 10.0))
        .symmetric(10.0);
    let mean = mean(&y);
    let mut title = match mean {
        Some(m) => format!("Tempo against the teacher · mean {m:+.0} %"),
        None => "Tempo against the teacher".to_string(),
    };
    if let Some(p) = &furi.ma.tempo_parts_pct {
        title.push_str(&format!(
            " · jo {:+.0} ha {:+.0} kyu {:+.0} %",
            p.jo, p.ha, p.kyu
        ));
    }
    let mut chart = Chart::new(title, SIZE, Span::new(0.0, furi.duration_s.max(1e-3)));
    chart.y = Some(range);
    chart.x_desc = "seconds into the furi (student)".into();
    chart.y_desc = "% faster than the teacher".into();
    chart.x_labels = super::chart::XLabels::Numbers(1);
    Some(
        chart
            .layer(Layer::Spans {
                spans: student_holds(furi),
                colour: super::SKY,
                opacity: 0.35,
            })
            .layer(Layer::Rule {
                y: 0.0,
                colour: MUTED,
            })
            .layer(Layer::Line {
                series: Series::new(x, y),
                stroke: super::Stroke {
                    colour: INK,
                    width: 2,
                    dash: super::Dash::Solid,
                },
            }),
    )
}

/// The student's holds (paired with the teacher's or added), seconds into the furi.
pub fn student_holds(furi: &FuriResult) -> Vec<(f64, f64)> {
    let paired = furi
        .ma
        .holds
        .iter()
        .map(|h| (h.student_start_s, h.student_end_s));
    let added = furi.ma.added_holds.iter().map(|h| (h.start_s, h.end_s));
    paired
        .chain(added)
        .map(|(a, b)| (a - furi.start_s, b - furi.start_s))
        .filter(|(a, b)| a.is_finite() && b.is_finite() && b > a)
        .collect()
}

fn mean(values: &[Option<f64>]) -> Option<f64> {
    let v: Vec<f64> = values.iter().flatten().copied().collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The drawn tempo curve; None when the report has none for this furi.
pub fn draw(furi: &FuriResult) -> Result<Option<Drawn>, FigureError> {
    tempo_chart(furi).map(|c| c.draw()).transpose()
}
