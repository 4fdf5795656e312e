//! Angle traces of the selected furi: per angle, a sparkline of the student's angle
//! (row `S`) and one of the teacher's (row `T`) at the aligned points of the warping
//! path, on a common scale, with the angle's name and mean absolute difference. With
//! several teacher takes a third row (`±`) draws her band: at each point, how far
//! the student may lie from the takes' mean and stay inside it, on the same scale
//! (a bar as tall as the teacher's swing is a band as wide as her movement); the
//! student's bars outside it are in the band's colour. The cursor column is the
//! point the stick figure shows.
//!
//! Azimuths are drawn as the report page draws them (`figures::traces`): unwrapped
//! along the trace, the teacher's within half a turn of the student's, and left out
//! (a gap) where the direction is near vertical and the azimuth means nothing.

use super::{STUDENT, TEACHER, band, cut_middle};

/// A student bar outside the teacher's band (several takes).
const OUTSIDE_BAND: Color = Color::LightRed;
/// The band's own row.
const BAND: Color = Color::DarkGray;
use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use furi_core::figures::traces::drawn_values;
use furi_core::report::{AngleTrace, FuriResult};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Sparkline, SparklineBar};

/// The label column: the name and |Δ|; wider when the pane has room for the
/// longest names (`r_shoulder_plane_azim`).
const LABEL_WIDTH: u16 = 17;
const WIDE_LABEL_WIDTH: u16 = 22;
/// `S ` / `T ` before each row.
const TAG_WIDTH: u16 = 2;

/// The least span of a sparkline's scale, degrees.
const MIN_RANGE_DEG: f64 = 10.0;

pub fn render(app: &App, frame: &mut Frame, area: Rect, focused: bool) {
    let block = pane_block(" Angles ", focused);
    let Some(furi) = app.selected_furi() else {
        frame.render_widget(
            Paragraph::new(Line::styled(
                "No furi selected.",
                Style::new().fg(Color::DarkGray),
            ))
            .block(block),
            area,
        );
        return;
    };
    let n = furi.traces.len();
    let time = app
        .cursor_time()
        .map(|t| format!(" · t {t:.2}s"))
        .unwrap_or_default();
    let order = match (app.worst_first, furi.band.is_some()) {
        (true, true) => " · by z",
        (true, false) => " · by |Δ|",
        (false, _) => "",
    };
    // The furi, then what fits beside the pane's name: the cursor's time, the angle
    // shown, the order, the keys.
    let room = (area.width as usize).saturating_sub(" Angles ".len() + 4);
    let mut title = format!(" {}", furi.name);
    let position = format!(" · {}/{}", if n == 0 { 0 } else { app.angle + 1 }, n);
    for part in [time.as_str(), position.as_str(), order, " · a/A w"] {
        if title.chars().count() + part.chars().count() < room {
            title.push_str(part);
        }
    }
    title.push(' ');
    let block = block.title(Line::from(title).right_aligned());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if n == 0 {
        let text = if furi.present {
            "No angle traces in the report."
        } else {
            "This furi is absent."
        };
        frame.render_widget(
            Paragraph::new(Line::styled(text, Style::new().fg(Color::DarkGray))),
            inner,
        );
        return;
    }
    let label = if inner.width >= 90 {
        WIDE_LABEL_WIDTH
    } else {
        LABEL_WIDTH
    };
    if inner.width <= label + TAG_WIDTH + 4 || inner.height < 2 {
        return;
    }
    let rows = if furi.band.is_some() { 3 } else { 2 };
    let fit = (inner.height / rows) as usize;
    let points = app.points();
    let order = app.angle_order();
    for (row, k) in (0..fit.min(n)).map(|r| (r, order[(app.angle + r) % n])) {
        let y = inner.y + rows * row as u16;
        let area = Rect {
            y,
            height: rows,
            ..inner
        };
        draw_angle(frame, area, label, furi, &furi.traces[k], app.point, points);
    }
}

/// The mean absolute difference the report gives for an angle.
fn mean_diff(furi: &FuriResult, name: &str) -> Option<f64> {
    furi.angles
        .iter()
        .find(|a| a.name == name)
        .map(|a| a.mean_abs_diff_deg)
}

fn draw_angle(
    frame: &mut Frame,
    area: Rect,
    label_width: u16,
    furi: &FuriResult,
    trace: &AngleTrace,
    point: usize,
    points: usize,
) {
    // Both ends of a name tell: `r_forearm_plane_elev` is not `..._azim`.
    let name = cut_middle(&trace.name, label_width as usize - 1);
    let (student, teacher) = drawn_values(trace, furi);
    let vertical = student.iter().all(Option::is_none) && !trace.student.is_empty();
    let diff = match mean_diff(furi, &trace.name) {
        Some(_) if vertical => "near vertical".to_string(),
        Some(d) => match band::z_rms(furi, &trace.name) {
            // With several teacher takes: how many of her spreads off, too.
            Some(z) => format!("|Δ| {d:.1}° z{z:.1}"),
            None => format!("|Δ| {d:.1}°"),
        },
        None => String::new(),
    };
    let widths = band::half_widths(furi, trace);
    let mut label_lines = vec![
        Line::styled(name, Style::new().add_modifier(Modifier::BOLD)),
        Line::styled(diff, Style::new().fg(Color::DarkGray)),
    ];
    if let Some(w) = widths.as_deref().and_then(band::median_half_width) {
        label_lines.push(Line::styled(
            format!("band ±{w:.1}°"),
            Style::new().fg(BAND),
        ));
    }
    let label = Paragraph::new(label_lines);
    frame.render_widget(
        label,
        Rect {
            width: label_width,
            ..area
        },
    );
    let plot = Rect {
        x: area.x + label_width + TAG_WIDTH,
        width: area.width - label_width - TAG_WIDTH,
        height: 1,
        ..area
    };
    let (lo, hi) = range(&student, &teacher);
    let width = plot.width as usize;
    let cursor = (points > 0).then(|| point * width / points.max(1));
    let outside = band::outside(furi, trace);
    for (row, (values, colour, tag)) in [(&student, STUDENT, "S"), (&teacher, TEACHER, "T")]
        .into_iter()
        .enumerate()
    {
        let marks = if row == 0 { outside.as_deref() } else { None };
        let y = plot.y + row as u16;
        frame.render_widget(
            Paragraph::new(Line::styled(tag, Style::new().fg(colour))),
            Rect {
                x: area.x + label_width,
                y,
                width: 1,
                height: 1,
            },
        );
        let bars = bars(values, width, lo, hi, cursor, marks);
        let spark = Sparkline::default()
            .data(bars)
            .max(8)
            .style(Style::new().fg(colour))
            .absent_value_symbol("·");
        frame.render_widget(
            spark,
            Rect {
                y: plot.y + row as u16,
                ..plot
            },
        );
    }
    if let Some(widths) = widths.filter(|_| area.height >= 3) {
        draw_band_row(frame, area, label_width, plot, &widths, hi - lo, cursor);
    }
}

/// The `±` row: the band's half-width at each point, on the plot's scale.
fn draw_band_row(
    frame: &mut Frame,
    area: Rect,
    label_width: u16,
    plot: Rect,
    widths: &[Option<f64>],
    scale: f64,
    cursor: Option<usize>,
) {
    let y = plot.y + 2;
    frame.render_widget(
        Paragraph::new(Line::styled("±", Style::new().fg(BAND))),
        Rect {
            x: area.x + label_width,
            y,
            width: 1,
            height: 1,
        },
    );
    let bars = bars(widths, plot.width as usize, 0.0, scale, cursor, None);
    let spark = Sparkline::default()
        .data(bars)
        .max(8)
        .style(Style::new().fg(BAND))
        .absent_value_symbol("·");
    frame.render_widget(spark, Rect { y, ..plot });
}

/// The common scale of student and teacher.
fn range(student: &[Option<f64>], teacher: &[Option<f64>]) -> (f64, f64) {
    let all = student
        .iter()
        .chain(teacher)
        .flatten()
        .copied()
        .filter(|v| v.is_finite());
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return (0.0, MIN_RANGE_DEG);
    }
    // A nearly still angle stays a nearly flat line instead of its noise filling the row.
    let centre = (lo + hi) / 2.0;
    let half = ((hi - lo) / 2.0).max(MIN_RANGE_DEG / 2.0);
    (centre - half, centre + half)
}

/// `values` resampled to `width` bars on 1..=8 (the eight heights of a one-row
/// sparkline; the lowest value still shows), the cursor's bar highlighted, and the
/// bars `outside` marks (outside the teacher's band) in the band's colour.
fn bars(
    values: &[Option<f64>],
    width: usize,
    lo: f64,
    hi: f64,
    cursor: Option<usize>,
    outside: Option<&[Option<bool>]>,
) -> Vec<SparklineBar> {
    if values.is_empty() {
        return Vec::new();
    }
    (0..width)
        .map(|c| {
            let i = (c * values.len() / width.max(1)).min(values.len() - 1);
            let v = values[i]
                .filter(|v| v.is_finite())
                .map(|v| (1.0 + (v - lo) / (hi - lo) * 7.0).round().clamp(1.0, 8.0) as u64);
            let bar = SparklineBar::from(v);
            if Some(c) == cursor {
                bar.style(Some(
                    Style::new()
                        .fg(Color::White)
                        .add_modifier(Modifier::REVERSED),
                ))
            } else if outside.and_then(|o| o.get(i).copied().flatten()) == Some(true) {
                bar.style(Some(Style::new().fg(OUTSIDE_BAND)))
            } else {
                bar
            }
        })
        .collect()
}
