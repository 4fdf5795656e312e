//! The sessions list: name, story, duration, score, status (with the one-line error
//! and a mark for warnings).
//!
//! The name is the file's, first (the story has its own column; sub-folders follow
//! it), and takes the width the other columns leave, so that `take1` and `take2`
//! are told apart; it is cut in the middle, keeping both ends, only when nothing
//! else fits.

use super::{cut_middle, duration, score_style};
use crate::app::sessions::{Session, Status, WriteState};
use crate::app::tui::state::App;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Paragraph, Row, Table, TableState, Wrap};

/// The status text and its style.
pub fn status_cell(s: &Session) -> Line<'static> {
    let (text, style) = match &s.status {
        Status::Waiting => ("waiting".to_string(), Style::new().fg(Color::DarkGray)),
        Status::Queued => ("queued".to_string(), Style::new().fg(Color::Blue)),
        Status::Analysing(f) => (
            format!("analysing {:>3.0}%", f * 100.0),
            Style::new().fg(Color::Yellow),
        ),
        Status::Done => match &s.write {
            WriteState::Written if s.from_report => {
                ("done (report)".to_string(), Style::new().fg(Color::Green))
            }
            WriteState::Written => ("done".to_string(), Style::new().fg(Color::Green)),
            WriteState::Failed { error, .. } => {
                (format!("done, {error}"), Style::new().fg(Color::Red))
            }
        },
        Status::Error(reason) => (format!("error: {reason}"), Style::new().fg(Color::Red)),
    };
    let mut spans = vec![Span::styled(text, style)];
    let warnings = s.report.as_ref().map_or(0, |r| r.warnings.len());
    if warnings > 0 {
        // The mark of a session with warnings; `d` lists them.
        spans.push(Span::styled(
            format!(" !{warnings}"),
            Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
        ));
    }
    Line::from(spans)
}

/// The name shown for a session: its file name, and the sub-folders below its
/// story's folder (`day2`) if any; the story is in its own column.
pub fn shown_name(s: &Session) -> (String, Option<String>) {
    let below_story = match &s.folder_story {
        Some(story) => s
            .name
            .strip_prefix(story.as_str())
            .and_then(|r| r.strip_prefix('/'))
            .unwrap_or(&s.name),
        None => &s.name,
    };
    match below_story.rsplit_once('/') {
        Some((folders, file)) => (file.to_string(), Some(folders.to_string())),
        None => (below_story.to_string(), None),
    }
}

/// The name in `width` columns: `take1.csv · day2` where it fits, else the file
/// name alone, else the file name cut in the middle.
fn fitted_name(file: &str, folders: Option<&str>, width: usize) -> String {
    if let Some(f) = folders {
        let whole = format!("{file} · {f}");
        if whole.chars().count() <= width {
            return whole;
        }
    }
    cut_middle(file, width)
}

fn name_len(name: &(String, Option<String>)) -> usize {
    name.0.chars().count() + name.1.as_ref().map_or(0, |f| f.chars().count() + 3)
}

fn story_cell(s: &Session, width: usize) -> Cell<'static> {
    match (&s.folder_story, &s.report) {
        (Some(story), _) => Cell::from(cut_middle(story, width)),
        // A file directly under sessions/: the story it matched best.
        (None, Some(r)) => Cell::from(Span::styled(
            cut_middle(&format!("{}*", r.story.name), width),
            Style::new().add_modifier(Modifier::ITALIC),
        )),
        (None, None) => Cell::from(Span::styled("?", Style::new().fg(Color::DarkGray))),
    }
}

/// The widths of the columns in `inner` columns of room: name, story, length (None:
/// dropped), score, status.
struct Widths {
    name: usize,
    story: usize,
    length: Option<usize>,
    status: usize,
}

const SCORE: usize = 5;
const LENGTH: usize = 6;
/// What the status needs to be read: `done (report)`, `analysing 42%` and a mark.
const STATUS_MIN: usize = 13;

fn widths(inner: usize, longest_name: usize, longest_story: usize, status_min: usize) -> Widths {
    let story = longest_story.clamp(5, 16);
    let fixed = |length: bool| story + SCORE + status_min + if length { LENGTH + 1 } else { 0 } + 4;
    // The length goes before the name is cut.
    let with_length = inner >= fixed(true) + longest_name.min(24);
    let room = inner.saturating_sub(fixed(with_length));
    let name = longest_name.min(room).max(8);
    let status = inner
        .saturating_sub(name + story + SCORE + 4 + if with_length { LENGTH + 1 } else { 0 })
        .max(4);
    Widths {
        name,
        story,
        length: with_length.then_some(LENGTH),
        status,
    }
}

/// The count, then the filter, the sort and errors first as far as they fit beside
/// the pane's name in `width` columns (the filter cut in the middle if it must be).
fn title(app: &App, shown: usize, width: usize) -> Line<'static> {
    let total = app.sessions.len();
    let room = width.saturating_sub(" Sessions ".len() + 3);
    let mut title = if shown == total {
        format!(" {total}")
    } else {
        format!(" {shown} of {total}")
    };
    if app.filter_editing || !app.filter.is_empty() {
        let cursor = if app.filter_editing { "▏" } else { "" };
        let left = room.saturating_sub(title.chars().count() + 5);
        title.push_str(&format!(
            " · /{}{cursor}",
            cut_middle(&app.filter, left.max(4))
        ));
    }
    let mut extras = Vec::new();
    if app.sort != crate::app::tui::listing::SortKey::Time {
        extras.push(format!(" · by {}", app.sort.name()));
    }
    if app.errors_first {
        extras.push(" · errors first".to_string());
    }
    for part in extras {
        if title.chars().count() + part.chars().count() < room {
            title.push_str(&part);
        }
    }
    title.push(' ');
    Line::from(title).right_aligned()
}

pub fn render(app: &App, frame: &mut Frame, area: Rect, block: Block<'static>) {
    let sessions = app.rows();
    let title_block = block.title(title(app, sessions.len(), area.width as usize));
    if sessions.is_empty() {
        let text = if app.sessions.is_empty() {
            vec![
                Line::raw("No sessions yet."),
                Line::styled(
                    "Recordings dropped in sessions/<story>/ appear here.",
                    Style::new().fg(Color::DarkGray),
                ),
            ]
        } else {
            vec![
                Line::raw(format!("No session matches '{}'.", app.filter)),
                Line::styled(
                    "Esc clears the filter; / types another.",
                    Style::new().fg(Color::DarkGray),
                ),
            ]
        };
        frame.render_widget(
            Paragraph::new(text)
                .block(title_block)
                .wrap(Wrap { trim: true }),
            area,
        );
        return;
    }
    let inner_width = area.width.saturating_sub(2) as usize;
    let names: Vec<(String, Option<String>)> = sessions.iter().map(|s| shown_name(s)).collect();
    let longest = names.iter().map(name_len).max().unwrap_or(8);
    let longest_story = sessions
        .iter()
        .map(|s| s.story().map(|t| t.chars().count() + 1).unwrap_or(1))
        .max()
        .unwrap_or(5);
    // The status needs what its rows say (an error may be cut: `d` shows it whole).
    let status_min = sessions
        .iter()
        .map(|s| status_cell(s).width())
        .max()
        .unwrap_or(7)
        .clamp(7, STATUS_MIN);
    let w = widths(inner_width, longest, longest_story, status_min);
    let rows: Vec<Row> = sessions
        .iter()
        .zip(&names)
        .map(|(s, name)| {
            let (dur, score) = match &s.report {
                Some(r) => (
                    Cell::from(duration(r.session.duration_s)),
                    Cell::from(Span::styled(
                        format!("{:.1}", r.summary.score),
                        score_style(r.summary.score),
                    )),
                ),
                None => (Cell::from(""), Cell::from("")),
            };
            let name = fitted_name(&name.0, name.1.as_deref(), w.name);
            let mut cells = vec![Cell::from(name), story_cell(s, w.story)];
            if w.length.is_some() {
                cells.push(dur);
            }
            cells.extend([score, Cell::from(status_cell(s))]);
            Row::new(cells)
        })
        .collect();
    let mut header = vec!["session", "story"];
    let mut constraints = vec![
        Constraint::Length(w.name as u16),
        Constraint::Length(w.story as u16),
    ];
    if let Some(l) = w.length {
        header.push("length");
        constraints.push(Constraint::Length(l as u16));
    }
    header.extend(["score", "status"]);
    constraints.extend([
        Constraint::Length(SCORE as u16),
        Constraint::Min(w.status as u16),
    ]);
    let header =
        Row::new(header).style(Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED));
    let selected = app
        .selected
        .as_ref()
        .and_then(|p| sessions.iter().position(|s| &s.path == p));
    let table = Table::new(rows, constraints)
        .header(header)
        .block(title_block)
        .row_highlight_style(Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD))
        .column_spacing(1);
    let mut state = TableState::default().with_selected(selected);
    frame.render_stateful_widget(table, area, &mut state);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_name_takes_the_room_left_and_the_status_keeps_its_own() {
        // 80 columns: a long name is not cut at a third of the pane.
        let w = widths(78, 27, 9, STATUS_MIN);
        assert_eq!(w.name, 27);
        assert!(w.status >= STATUS_MIN);
        assert_eq!(w.length, Some(LENGTH));
        // Narrow: the length goes first, then the name is cut.
        let w = widths(50, 27, 9, STATUS_MIN);
        assert_eq!(w.length, None);
        assert!(w.name < 27 && w.name >= 8);
        assert_eq!(w.name + w.story + SCORE + w.status + 4, 50);
        assert_eq!(
            fitted_name("take3.csv", Some("day2"), 16),
            "take3.csv · day2"
        );
        assert_eq!(fitted_name("take3.csv", Some("day2"), 12), "take3.csv");
        assert_eq!(fitted_name("student1-take3.csv", None, 12), "stude…e3.csv");
    }
}
