//! The timeline of a take: each furi found as a labelled span over the take's time
//! axis, the teacher's duration of that furi drawn below it from the same start, the
//! gaps between them with their lengths, and the furi that are absent.

use super::chart::{Drawn, PlotArea};
use super::scale::Span;
use super::{FURI_COLOURS, FigureError, GRID, INK, MUTED, VERMILLION, fit_label, svg, text};
use crate::report::Report;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

pub const WIDTH: u32 = 960;
const HEIGHT: u32 = 150;
/// Extra height for the line that lists the absent furi.
const ABSENT_LINE: u32 = 20;

/// The time the axis runs to: the take's length, or further if a teacher's
/// duration drawn from a furi's start reaches beyond it.
pub fn length(report: &Report) -> f64 {
    report
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| (f.start_s + f.teacher_duration_s).max(f.end_s))
        .fold(report.session.duration_s, f64::max)
        .max(1e-3)
}

/// The colour of the `index`th furi of the report: one per story furi, so that a
/// furi danced twice keeps its colour.
pub fn furi_colour(report: &Report, index: usize) -> RGBColor {
    let name = report.furi.get(index).map(|f| f.name.as_str());
    let k = report
        .story
        .references
        .iter()
        .position(|r| Some(r.name.as_str()) == name)
        .unwrap_or(index);
    FURI_COLOURS[k % FURI_COLOURS.len()]
}

/// The gaps between consecutive furi found (and before the first and after the
/// last), seconds from the take's start: (from, to).
pub fn gaps(report: &Report) -> Vec<(f64, f64)> {
    let mut spans: Vec<(f64, f64)> = report
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| (f.start_s, f.end_s))
        .collect();
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let mut at = 0.0;
    for (s, e) in spans {
        if s > at {
            out.push((at, s));
        }
        at = at.max(e);
    }
    if report.session.duration_s > at {
        out.push((at, report.session.duration_s));
    }
    out
}

/// The timeline, with where its plotting area lies (x: seconds, y: 0 the bottom of
/// the teacher's row, 2 the top of the student's).
pub fn draw(report: &Report) -> Result<Drawn, FigureError> {
    let absent: Vec<&str> = report
        .furi
        .iter()
        .filter(|f| !f.present)
        .map(|f| f.name.as_str())
        .collect();
    let height = HEIGHT + if absent.is_empty() { 0 } else { ABSENT_LINE };
    let x = Span::new(0.0, length(report));
    let y = Span::new(0.0, 2.0);
    let mut plot = None;
    let svg = svg((WIDTH, height), |root| {
        let (upper, lower) = root.split_vertically(HEIGHT);
        let mut chart = ChartBuilder::on(&upper)
            .margin_top(8)
            .margin_right(14)
            .x_label_area_size(34)
            .y_label_area_size(64)
            .build_cartesian_2d(x.range(), y.range())?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(0)
            .x_labels(12)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .label_style(text(10.0, INK, HPos::Center, VPos::Center))
            .axis_desc_style(text(10.0, MUTED, HPos::Center, VPos::Center))
            .x_desc("seconds into the take")
            .axis_style(MUTED)
            .bold_line_style(GRID)
            .light_line_style(TRANSPARENT)
            .draw()?;
        let area = chart.plotting_area();
        let area_of = PlotArea {
            low: chart.backend_coord(&(x.lo, y.lo)),
            high: chart.backend_coord(&(x.hi, y.hi)),
            x,
            y,
        };
        plot = Some(area_of);
        let px_per_s = f64::from(area_of.high.0 - area_of.low.0) / x.width();
        // A label just inside the start of a span, on a row.
        let label_at = |at: f64, row: f64, label: String, size: f64| -> Result<(), FigureError> {
            let (px, py) = chart.backend_coord(&(at, row));
            let style = text(size, INK, HPos::Left, VPos::Center);
            root.draw(&Text::new(label, (px + 4, py), style))?;
            Ok(())
        };
        // The take itself, a pale band on the student's row; the gaps show through.
        area.draw(&Rectangle::new(
            [(0.0, 1.35), (report.session.duration_s, 1.65)],
            RGBColor(0xEE, 0xEE, 0xEE).filled(),
        ))?;
        for (from, to) in gaps(report) {
            let label = format!("{:.1} s", to - from);
            if (to - from) * px_per_s > 44.0 {
                area.draw(&Text::new(
                    label,
                    ((from + to) / 2.0, 1.5),
                    text(9.0, MUTED, HPos::Center, VPos::Center),
                ))?;
            }
        }
        for (i, f) in report.furi.iter().enumerate().filter(|(_, f)| f.present) {
            let colour = furi_colour(report, i);
            let student = [(f.start_s, 1.1), (f.end_s, 1.9)];
            area.draw(&Rectangle::new(student, colour.mix(0.35).filled()))?;
            area.draw(&Rectangle::new(student, colour.stroke_width(2)))?;
            let room = (f.end_s - f.start_s) * px_per_s - 6.0;
            let full = format!("{} {:.1} s", f.name, f.duration_s);
            if let Some(label) = fit_label(&full, room, 10.0)
                .filter(|l| *l == full)
                .or_else(|| fit_label(&f.name, room, 10.0))
            {
                label_at(f.start_s, 1.5, label, 10.0)?;
            }
            let teacher = [(f.start_s, 0.25), (f.start_s + f.teacher_duration_s, 0.75)];
            area.draw(&Rectangle::new(teacher, colour.mix(0.12).filled()))?;
            area.draw(&Rectangle::new(teacher, colour.stroke_width(1)))?;
            let room = f.teacher_duration_s * px_per_s - 6.0;
            if let Some(label) = fit_label(&format!("{:.1} s", f.teacher_duration_s), room, 9.0) {
                label_at(f.start_s, 0.5, label, 9.0)?;
            }
        }
        // Row names in the left margin, where the y labels would be.
        for (row, name) in [(1.5, "student"), (0.5, "teacher")] {
            let (px, py) = chart.backend_coord(&(0.0, row));
            root.draw(&Text::new(
                name,
                (px - 8, py),
                text(10.0, INK, HPos::Right, VPos::Center),
            ))?;
        }
        if !absent.is_empty() {
            lower.draw(&Text::new(
                format!("absent: {}", absent.join(", ")),
                (64, 4),
                text(10.0, VERMILLION, HPos::Left, VPos::Top),
            ))?;
        }
        Ok(())
    })?;
    let plot = plot.ok_or_else(|| FigureError("no plotting area".into()))?;
    Ok(Drawn { svg, plot })
}
