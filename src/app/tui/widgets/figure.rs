//! A stick figure at the selected point of the furi, front and side views on a
//! braille canvas, the student drawn over the teacher, both in the corrected body
//! frame (origin the waist centroid: the figures share their pelvis). Without
//! colour the teacher is drawn in dots (`•`) under the student's braille lines, and
//! the legend says so.

use super::{STUDENT, TEACHER};
use crate::app::event::{FuriFigure, Pose};
use crate::app::tui::state::{App, FigureState};
use crate::app::tui::theme::ColorMode;
use crate::app::tui::ui::pane_block;
use furi_core::figures::scale::equal_scale;
use furi_core::skeleton::{View, segments};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment};

/// Bounds that hold every pose of the furi (so the figure does not jump while moving
/// along it), with equal scale on both axes for a braille canvas of `cols` x `rows`.
fn bounds(figure: &FuriFigure, view: View, cols: u16, rows: u16) -> ([f64; 2], [f64; 2]) {
    let Some(extent) = figure.extent(view) else {
        return ([-1000.0, 1000.0], [-1000.0, 1000.0]);
    };
    // Braille dots: 2 per column, 4 per row; a cell is about twice as tall as wide,
    // so one dot is about square.
    let dots = (f64::from(cols.max(1)) * 2.0, f64::from(rows.max(1)) * 4.0);
    let (x, y) = equal_scale(extent, 60.0, dots);
    ([x.lo, x.hi], [y.lo, y.hi])
}

fn draw_pose(ctx: &mut Context, pose: &Pose, view: View, color: Color) {
    for ((x1, y1), (x2, y2)) in segments(pose, view) {
        ctx.draw(&Segment::new(x1, y1, x2, y2, color));
    }
}

pub fn render(app: &App, frame: &mut Frame, area: Rect, focused: bool) {
    let block = pane_block(" Figure ", focused);
    let message = |frame: &mut Frame, text: String| {
        frame.render_widget(
            Paragraph::new(Line::styled(text, Style::new().fg(Color::DarkGray)))
                .block(block.clone()),
            area,
        );
    };
    let Some(session) = app.selected_session() else {
        return message(frame, "No session selected.".into());
    };
    let Some(furi) = app.selected_furi() else {
        return message(frame, "No furi selected.".into());
    };
    let figure = match app.figures.get(&session.path) {
        Some(FigureState::Ready { figures, .. }) => {
            figures.furi.get(app.furi).and_then(|f| f.as_ref())
        }
        Some(FigureState::Failed { reason, .. }) => {
            return message(frame, format!("No figure: {reason}"));
        }
        _ => return message(frame, "Preparing the figure…".into()),
    };
    let Some(figure) = figure.filter(|f| !f.student.is_empty()) else {
        return message(
            frame,
            if furi.present {
                "No poses for this furi.".into()
            } else {
                "This furi is absent.".into()
            },
        );
    };
    let i = app.point.min(figure.student.len() - 1);
    let plain = app.colors == ColorMode::None;
    let legend = if plain {
        Line::from(" ⣿ student • teacher ")
    } else {
        Line::from(vec![
            Span::styled(" ━ student", Style::new().fg(STUDENT)),
            Span::styled(" ━ teacher ", Style::new().fg(TEACHER)),
        ])
    };
    // The point, then its time and frames where the title has room for them beside
    // the pane's name and the legend (the angles' title has the time too).
    let room = (area.width as usize).saturating_sub(2 + " Figure ".len() + legend.width() + 1);
    let mut title = format!(" {}/{}", i + 1, figure.student.len());
    let time = app.cursor_time().map(|t| format!(" · t {t:.2}s"));
    let frames = furi
        .aligned_frames
        .get(i)
        .map(|[s, t]| format!(" · frames {s}↔{t}"));
    for part in [time, frames].into_iter().flatten() {
        if title.chars().count() + part.chars().count() < room {
            title.push_str(&part);
        }
    }
    title.push(' ');
    let block = block.title(title).title(legend.right_aligned());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let halves: [Rect; 2] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(inner);
    for (view, half) in View::BOTH.into_iter().zip(halves) {
        let name = view.name();
        let (xb, yb) = bounds(figure, view, half.width, half.height);
        let student = figure.student[i];
        let teacher = figure.teacher.get(i).copied();
        if plain {
            // Two canvases, the teacher's dots first: the student's braille cells are
            // drawn over them, and the cells where only the teacher is keep a dot.
            let canvas = |marker, pose: Option<Pose>| {
                Canvas::default()
                    .marker(marker)
                    .x_bounds(xb)
                    .y_bounds(yb)
                    .paint(move |ctx| {
                        if let Some(p) = &pose {
                            draw_pose(ctx, p, view, Color::Reset);
                        }
                    })
            };
            frame.render_widget(canvas(Marker::Dot, teacher), half);
            frame.render_widget(canvas(Marker::Braille, Some(student)), half);
            let label = Rect {
                width: (name.chars().count() as u16).min(half.width),
                height: 1.min(half.height),
                ..half
            };
            frame.render_widget(Paragraph::new(name), label);
            continue;
        }
        let canvas = Canvas::default()
            .marker(Marker::Braille)
            .x_bounds(xb)
            .y_bounds(yb)
            .paint(move |ctx| {
                if let Some(t) = &teacher {
                    draw_pose(ctx, t, view, TEACHER);
                }
                // The student on its own layer, over the teacher.
                ctx.layer();
                draw_pose(ctx, &student, view, STUDENT);
                ctx.print(
                    xb[0],
                    yb[1],
                    Span::styled(name, Style::new().fg(Color::DarkGray)),
                );
            });
        frame.render_widget(canvas, half);
    }
}
