//! The timeline of the selected session: each furi as a labelled span over the
//! session's time axis (gaps dotted), the teacher's duration as a line from the same
//! start below it, the axis, and the furi that are absent.

use super::furi_colour;
use crate::app::sessions::Status;
use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use furi_core::report::Report;
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{LineGauge, Paragraph, Widget, Wrap};

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let block = pane_block(" Timeline ", false);
    let Some(session) = app.selected_session() else {
        frame.render_widget(
            Paragraph::new(Line::styled(
                "No session selected.",
                Style::new().fg(Color::DarkGray),
            ))
            .block(block),
            area,
        );
        return;
    };
    let block = block.title(Line::from(format!(" {} ", session.name)).right_aligned());
    if let Some(report) = &session.report {
        let inner = block.inner(area);
        frame.render_widget(block, area);
        frame.render_widget(
            Timeline {
                report,
                selected: app.furi,
            },
            inner,
        );
        return;
    }
    match &session.status {
        Status::Analysing(f) => {
            let inner = block.inner(area);
            frame.render_widget(block, area);
            let gauge = LineGauge::default()
                .filled_style(Style::new().fg(Color::Yellow))
                .unfilled_style(Style::new().fg(Color::DarkGray))
                .ratio(f64::from(*f).clamp(0.0, 1.0))
                .label(format!("analysing {:>3.0}% ", f * 100.0));
            frame.render_widget(
                gauge,
                Rect {
                    height: 1.min(inner.height),
                    ..inner
                },
            );
        }
        Status::Error(reason) => {
            let p = Paragraph::new(Line::styled(reason.clone(), Style::new().fg(Color::Red)))
                .wrap(Wrap { trim: true });
            frame.render_widget(p.block(block), area);
        }
        Status::Queued => {
            frame.render_widget(Paragraph::new("Queued for analysis.").block(block), area)
        }
        Status::Waiting | Status::Done => {
            let p = Paragraph::new(Line::styled(
                "Waiting for the file to be complete.",
                Style::new().fg(Color::DarkGray),
            ));
            frame.render_widget(p.block(block), area);
        }
    }
}

/// The spans themselves, drawn straight into the buffer (labels clipped to their span).
pub struct Timeline<'a> {
    pub report: &'a Report,
    pub selected: usize,
}

impl Timeline<'_> {
    fn length(&self) -> f64 {
        let ends = self
            .report
            .furi
            .iter()
            .filter(|f| f.present)
            .map(|f| (f.start_s + f.teacher_duration_s).max(f.end_s));
        let d = ends.fold(self.report.session.duration_s, f64::max);
        if d.is_finite() && d > 0.0 { d } else { 1.0 }
    }
}

impl Widget for Timeline<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        if area.height == 0 || area.width < 12 {
            return;
        }
        let (label_width, labels) = if area.width >= 60 {
            (8, ["student", "teacher"])
        } else {
            (2, ["S", "T"])
        };
        let track = Rect {
            x: area.x + label_width,
            width: area.width - label_width,
            ..area
        };
        let length = self.length();
        let width = track.width as f64;
        let col = |t: f64| ((t / length * width).floor().clamp(0.0, width)) as u16;
        let dim = Style::new().fg(Color::DarkGray);
        for (row, label) in labels.iter().enumerate().take(area.height as usize) {
            let y = area.y + row as u16;
            buf.set_stringn(area.x, y, label, label_width as usize - 1, dim);
            if row == 0 {
                buf.set_string(track.x, y, "·".repeat(track.width as usize), dim);
            }
            for (i, f) in self
                .report
                .furi
                .iter()
                .enumerate()
                .filter(|(_, f)| f.present)
            {
                let colour = furi_colour(self.report, &f.name);
                let length = if row == 0 {
                    f.duration_s
                } else {
                    f.teacher_duration_s
                };
                let x0 = col(f.start_s).min(track.width.saturating_sub(1));
                let x1 = col(f.start_s + length).clamp(x0 + 1, track.width);
                let span = (x1 - x0) as usize;
                let selected = i == self.selected;
                let (fill, style, label) = if row == 0 {
                    let style = if selected {
                        Style::new()
                            .fg(Color::Black)
                            .bg(Color::White)
                            .add_modifier(Modifier::BOLD | Modifier::UNDERLINED)
                    } else {
                        Style::new().fg(Color::Black).bg(colour)
                    };
                    (" ", style, f.name.clone())
                } else {
                    let style = if selected {
                        Style::new()
                            .fg(Color::White)
                            .add_modifier(Modifier::BOLD | Modifier::UNDERLINED)
                    } else {
                        Style::new().fg(colour)
                    };
                    ("━", style, format!("{:.1}s", f.teacher_duration_s))
                };
                buf.set_string(track.x + x0, y, fill.repeat(span), style);
                buf.set_stringn(track.x + x0, y, &label, span, style);
                let holds = if row == 0 {
                    student_holds(f)
                } else {
                    teacher_holds(self.report, i)
                };
                for (a, b) in holds {
                    let h0 = col(a).clamp(x0, x1 - 1);
                    let h1 = col(b).clamp(h0 + 1, x1);
                    for x in h0..h1 {
                        mark_hold(&mut buf[(track.x + x, y)], fill);
                    }
                }
            }
        }
        if area.height >= 3 {
            axis(
                buf,
                Rect {
                    y: area.y + 2,
                    height: 1,
                    ..track
                },
                length,
            );
        }
        if area.height >= 4 {
            let absent: Vec<&str> = self
                .report
                .furi
                .iter()
                .filter(|f| !f.present)
                .map(|f| f.name.as_str())
                .collect();
            let y = area.y + 3;
            if absent.is_empty() {
                buf.set_string(
                    track.x,
                    y,
                    "  student",
                    Style::new().fg(Color::Black).bg(Color::Cyan),
                );
                buf.set_string(track.x + 10, y, "━━ teacher duration   ··· gap", dim);
                if self.report.furi.iter().any(|f| {
                    !f.ma.holds.is_empty()
                        || !f.ma.added_holds.is_empty()
                        || !f.ma.skipped_holds.is_empty()
                }) {
                    buf.set_stringn(
                        track.x + 41,
                        y,
                        format!("{HOLD} hold"),
                        track.width.saturating_sub(41) as usize,
                        dim,
                    );
                }
            } else {
                buf.set_stringn(
                    track.x,
                    y,
                    format!("absent: {}", absent.join(", ")),
                    track.width as usize,
                    Style::new().fg(Color::Red),
                );
            }
        }
    }
}

/// How a hold is marked inside a span.
const HOLD: &str = "▄";

/// A hold over the span's fill is `▄`; over its label the label stays readable,
/// underlined.
fn mark_hold(cell: &mut ratatui::buffer::Cell, fill: &str) {
    if cell.symbol() == fill {
        cell.set_symbol(HOLD);
    } else {
        let style = cell.style().add_modifier(Modifier::UNDERLINED);
        cell.set_style(style);
    }
}

/// The student's holds in a furi (paired or added), session seconds.
fn student_holds(f: &crate::report::FuriResult) -> Vec<(f64, f64)> {
    f.ma.holds
        .iter()
        .map(|h| (h.student_start_s, h.student_end_s))
        .chain(f.ma.added_holds.iter().map(|h| (h.start_s, h.end_s)))
        .collect()
}

/// The teacher's holds of the `index`th furi (paired or skipped), on the session's
/// axis as the teacher's line is drawn: from the student's start.
fn teacher_holds(report: &Report, index: usize) -> Vec<(f64, f64)> {
    let (Some(f), Some(reference)) = (report.furi.get(index), report.reference_of(index)) else {
        return Vec::new();
    };
    let shift = f.start_s - reference.start_s;
    f.ma.holds
        .iter()
        .map(|h| (h.teacher_start_s, h.teacher_end_s))
        .chain(f.ma.skipped_holds.iter().map(|h| (h.start_s, h.end_s)))
        .map(|(a, b)| (a + shift, b + shift))
        .collect()
}

/// Seconds along the track, labels where they fit.
fn axis(buf: &mut Buffer, track: Rect, length: f64) {
    let dim = Style::new().fg(Color::DarkGray);
    buf.set_string(track.x, track.y, "─".repeat(track.width as usize), dim);
    let per_col = length / track.width as f64;
    // The smallest step that leaves some eight columns per label.
    let step = [
        1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1800.0,
    ]
    .into_iter()
    .find(|s| s / per_col >= 8.0)
    .unwrap_or(3600.0);
    let mut next_free = 0u16;
    let mut t = 0.0;
    while t <= length {
        let x = (t / per_col).floor() as u16;
        let label = if t == 0.0 {
            "0".to_string()
        } else {
            format!("{}s", t as u64)
        };
        if x >= next_free && x as usize + 1 + label.len() <= track.width as usize {
            buf.set_string(track.x + x, track.y, "┴", dim);
            buf.set_string(track.x + x + 1, track.y, &label, dim);
            next_free = x + label.len() as u16 + 2;
        }
        t += step;
    }
}
