//! A student's takes of one story as small multiples: per furi, the score, the
//! duration difference and the tempo over the takes, one chart each, the takes in
//! order along the x axis. A furi absent from a take is a hollow mark on the axis.

use super::chart::{Chart, Layer, Series, XLabels};
use super::scale::Span;
use super::{BLUE, FigureError, MUTED, STUDENT, VERMILLION};
use crate::report::{FuriResult, Report};

pub const SIZE: (u32, u32) = (300, 170);

/// One take: a short label for the axis and its report.
#[derive(Clone, Copy, Debug)]
pub struct Take<'a> {
    pub label: &'a str,
    pub report: &'a Report,
}

/// The instance of a furi with the best score in a take (a furi may be danced
/// twice); None when it is absent.
pub fn best_instance<'a>(report: &'a Report, name: &str) -> Option<&'a FuriResult> {
    report
        .furi
        .iter()
        .filter(|f| f.present && f.name == name)
        .max_by(|a, b| a.score.total_cmp(&b.score))
}

fn axis(takes: &[Take]) -> (Vec<f64>, Span, Vec<String>) {
    let x: Vec<f64> = (0..takes.len()).map(|i| i as f64).collect();
    let span = Span::new(-0.5, takes.len().max(1) as f64 - 0.5);
    let names = takes.iter().map(|t| t.label.to_string()).collect();
    (x, span, names)
}

/// A chart of one value per take, `None` where the furi is absent (a hollow mark at
/// `absent_at`).
fn per_take(
    title: String,
    y_desc: &str,
    takes: &[Take],
    values: Vec<Option<f64>>,
    absent: Vec<bool>,
    absent_at: f64,
) -> Chart {
    let (x, span, names) = axis(takes);
    let absent_marks: Vec<Option<f64>> = absent.iter().map(|a| a.then_some(absent_at)).collect();
    // The line joins the takes the furi was found in, across the absent ones.
    let (line_x, line_y): (Vec<f64>, Vec<Option<f64>>) = x
        .iter()
        .zip(&values)
        .filter(|(_, v)| v.is_some())
        .map(|(x, v)| (*x, *v))
        .unzip();
    let mut chart = Chart::new(title, SIZE, span)
        .layer(Layer::Line {
            series: Series::new(line_x, line_y),
            stroke: STUDENT,
        })
        .layer(Layer::Points {
            series: Series::new(x.clone(), values),
            colour: BLUE,
            filled: true,
        })
        .layer(Layer::Points {
            series: Series::new(x, absent_marks),
            colour: VERMILLION,
            filled: false,
        });
    chart.y_desc = y_desc.into();
    chart.x_labels = XLabels::Names;
    chart.names = names;
    chart
}

/// The best instance of a furi in each take.
fn instances<'a>(takes: &[Take<'a>], furi: &str) -> Vec<Option<&'a FuriResult>> {
    takes
        .iter()
        .map(|t| best_instance(t.report, furi))
        .collect()
}

/// A chart of one value of a furi per take; absent where the furi is.
fn per_furi(
    title: &str,
    y_desc: &str,
    takes: &[Take],
    found: &[Option<&FuriResult>],
    value: impl Fn(&FuriResult) -> Option<f64>,
) -> Chart {
    per_take(
        title.into(),
        y_desc,
        takes,
        found.iter().map(|f| f.and_then(&value)).collect(),
        found.iter().map(Option::is_none).collect(),
        0.0,
    )
}

/// A y range symmetric about zero holding the values, with a rule at zero.
fn about_zero(mut chart: Chart, values: impl IntoIterator<Item = f64>) -> Chart {
    let y = Span::of(values.into_iter().chain([0.0]))
        .unwrap_or(Span::new(-10.0, 10.0))
        .symmetric(10.0);
    chart.y = Some(y);
    chart.layers.insert(
        0,
        Layer::Rule {
            y: 0.0,
            colour: MUTED,
        },
    );
    chart
}

/// The furi's score (0..100) over the takes.
pub(crate) fn score_chart(takes: &[Take], furi: &str) -> Chart {
    let mut chart = per_furi("Score", "score", takes, &instances(takes, furi), |f| {
        Some(f.score)
    });
    chart.y = Some(Span::new(0.0, 100.0));
    chart
}

/// The furi's duration difference from the teacher's (percent) over the takes.
pub(crate) fn duration_chart(takes: &[Take], furi: &str) -> Chart {
    let found = instances(takes, furi);
    let value = |f: &FuriResult| Some(f.duration_diff_pct).filter(|v| v.is_finite());
    let chart = per_furi(
        "Duration against the teacher",
        "% longer",
        takes,
        &found,
        value,
    );
    about_zero(chart, found.iter().flatten().filter_map(|f| value(f)))
}

/// Mean, lowest and highest of a furi's tempo curve.
pub fn tempo_summary(f: &FuriResult) -> Option<(f64, f64, f64)> {
    let v: Vec<f64> = f
        .tempo_pct
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = Span::of(v.iter().copied()).map(|s| (s.lo, s.hi))?;
    // Span widens a single value; the curve's own extremes are wanted.
    let (lo, hi) = if v.len() == 1 { (v[0], v[0]) } else { (lo, hi) };
    Some((v.iter().sum::<f64>() / v.len() as f64, lo, hi))
}

/// The furi's tempo over the takes: the mean of its tempo curve, and shaded, the
/// range the curve ran through inside the furi.
pub(crate) fn tempo_chart(takes: &[Take], furi: &str) -> Chart {
    let found = instances(takes, furi);
    let summary: Vec<Option<(f64, f64, f64)>> =
        found.iter().map(|f| f.and_then(tempo_summary)).collect();
    let chart = per_furi(
        "Tempo: mean, and its range inside the furi",
        "% faster",
        takes,
        &found,
        |f| tempo_summary(f).map(|s| s.0),
    );
    let mut chart = about_zero(
        chart,
        summary.iter().flatten().flat_map(|(_, lo, hi)| [*lo, *hi]),
    );
    let (x, _, _) = axis(takes);
    chart.layers.insert(
        1,
        Layer::Band {
            x,
            lower: summary.iter().map(|s| s.map(|s| s.1)).collect(),
            upper: summary.iter().map(|s| s.map(|s| s.2)).collect(),
            colour: BLUE,
            opacity: 0.15,
        },
    );
    chart
}

/// The session score over the takes.
pub(crate) fn session_score_chart(takes: &[Take]) -> Chart {
    let values = takes.iter().map(|t| Some(t.report.summary.score)).collect();
    let mut chart = per_take(
        "Session score".into(),
        "score",
        takes,
        values,
        vec![false; takes.len()],
        0.0,
    );
    chart.y = Some(Span::new(0.0, 100.0));
    chart.size = (SIZE.0 * 2, SIZE.1);
    chart
}

/// Draws a chart to SVG.
pub fn draw(chart: &Chart) -> Result<String, FigureError> {
    chart.draw().map(|d| d.svg)
}
