//! Drawing: `draw(&App, frame)` is pure, everything it shows comes from the state.
//!
//! Two layouts: compact (up to 80x24 and a bit more: panes stacked, the detail pane
//! cycles angles / tempo / figure with `v`) and wide (sessions beside timeline and
//! furi table; angles, tempo and figure side by side). Panes are dropped, smallest
//! first, when there is no room.

use super::state::{App, DetailView, Pane, View};
use super::widgets::{
    cut_middle, details, figure, furi_table, history, sessions_table, tempo, timeline, traces,
};
use crate::app::event::WatcherMode;
use crate::app::sessions::Counts;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, BorderType, Clear, Paragraph, Wrap};

/// Below this the screen only says it is too small.
pub const MIN_SIZE: (u16, u16) = (40, 8);

/// Where each pane goes; None when it does not fit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Areas {
    pub sessions: Option<Rect>,
    pub timeline: Option<Rect>,
    pub furi: Option<Rect>,
    /// Angle traces, or in compact layouts whichever view is chosen.
    pub detail: Option<Rect>,
    pub tempo: Option<Rect>,
    pub figure: Option<Rect>,
    pub status: Option<Rect>,
}

pub fn areas(area: Rect) -> Areas {
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        return Areas::default();
    }
    let [body, status] = Layout::vertical([Constraint::Min(1), Constraint::Length(1)]).areas(area);
    let mut a = Areas {
        status: Some(status),
        ..Areas::default()
    };
    if area.width >= 110 && area.height >= 32 {
        let [top, bottom] =
            Layout::vertical([Constraint::Percentage(55), Constraint::Min(10)]).areas(body);
        let [sessions, right] =
            Layout::horizontal([Constraint::Percentage(45), Constraint::Min(40)]).areas(top);
        let [timeline, furi] =
            Layout::vertical([Constraint::Length(6), Constraint::Min(5)]).areas(right);
        a.sessions = Some(sessions);
        a.timeline = Some(timeline);
        a.furi = Some(furi);
        bottom_row(bottom, &mut a);
        return a;
    }
    let h = body.height;
    if h >= 22 {
        let [s, t, f, d] = Layout::vertical([
            Constraint::Length(6),
            Constraint::Length(4),
            Constraint::Length(7),
            Constraint::Min(5),
        ])
        .areas(body);
        a.sessions = Some(s);
        a.timeline = Some(t);
        a.furi = Some(f);
        bottom_row(d, &mut a);
    } else if h >= 16 {
        let [s, t, f] = Layout::vertical([
            Constraint::Length(6),
            Constraint::Length(4),
            Constraint::Min(6),
        ])
        .areas(body);
        a.sessions = Some(s);
        a.timeline = Some(t);
        a.furi = Some(f);
    } else if h >= 11 {
        let [s, f] = Layout::vertical([Constraint::Min(4), Constraint::Length(6)]).areas(body);
        a.sessions = Some(s);
        a.furi = Some(f);
    } else {
        a.sessions = Some(body);
    }
    a
}

/// Angles, then the figure and the tempo curve when the row is wide enough.
fn bottom_row(area: Rect, a: &mut Areas) {
    if area.width >= 120 {
        let [d, t, f] = Layout::horizontal([
            Constraint::Percentage(42),
            Constraint::Percentage(24),
            Constraint::Percentage(34),
        ])
        .areas(area);
        (a.detail, a.tempo, a.figure) = (Some(d), Some(t), Some(f));
    } else if area.width >= 100 {
        let [d, f] = Layout::horizontal([Constraint::Percentage(58), Constraint::Percentage(42)])
            .areas(area);
        (a.detail, a.figure) = (Some(d), Some(f));
    } else {
        a.detail = Some(area);
    }
}

/// Draws the whole screen, then brings it to the colours the terminal takes.
pub fn draw(app: &App, frame: &mut Frame) {
    draw_panes(app, frame);
    app.colors.finish(frame.buffer_mut());
}

/// The body (all but the status line) of a screen that is large enough.
fn body(area: Rect) -> Rect {
    Rect {
        height: area.height.saturating_sub(1),
        ..area
    }
}

fn draw_panes(app: &App, frame: &mut Frame) {
    let area = frame.area();
    let mut a = areas(area);
    let Some(status) = a.status else {
        let text = format!("furi needs at least {}x{}", MIN_SIZE.0, MIN_SIZE.1);
        frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
        return;
    };
    if let Some(view) = app.view {
        match view {
            View::Details => details::render(app, frame, body(area)),
            View::History => history::render(app, frame, body(area)),
        }
        frame.render_widget(status_line(app, status.width), status);
        if app.help {
            draw_help(frame, area);
        }
        return;
    }
    if app.zoom && a.detail.is_some() {
        // The detail pane over the whole body: the figure is usable at 80x24.
        a = Areas {
            detail: Some(body(area)),
            status: a.status,
            ..Areas::default()
        };
    }
    if let Some(r) = a.sessions {
        sessions_table::render(
            app,
            frame,
            r,
            pane_block("Sessions", app.focus == Pane::Sessions),
        );
    }
    if let Some(r) = a.timeline {
        timeline::render(app, frame, r);
    }
    if let Some(r) = a.furi {
        furi_table::render(app, frame, r, app.focus == Pane::Furi);
    }
    if let Some(r) = a.detail {
        let focused = app.focus == Pane::Detail;
        match app.detail {
            DetailView::Angles => traces::render(app, frame, r, focused),
            DetailView::Tempo => tempo::render(app, frame, r, focused),
            DetailView::Figure => figure::render(app, frame, r, focused),
        }
    }
    if let Some(r) = a.tempo {
        tempo::render(app, frame, r, false);
    }
    if let Some(r) = a.figure {
        figure::render(app, frame, r, false);
    }
    frame.render_widget(status_line(app, status.width), status);
    if app.help {
        draw_help(frame, area);
    }
}

/// A pane's frame; the focused pane's border stands out.
pub fn pane_block(title: impl Into<Line<'static>>, focused: bool) -> Block<'static> {
    let style = if focused {
        Style::new().fg(Color::Cyan)
    } else {
        Style::new().fg(Color::DarkGray)
    };
    let border = if focused {
        BorderType::Thick
    } else {
        BorderType::Plain
    };
    Block::bordered()
        .border_type(border)
        .border_style(style)
        .title(title)
}

fn counts_text(c: &Counts, short: bool) -> String {
    let mut parts = vec![if short {
        format!("{}", c.total)
    } else {
        format!("{} session{}", c.total, if c.total == 1 { "" } else { "s" })
    }];
    for (n, word) in [
        (c.waiting, "waiting"),
        (c.queued, "queued"),
        (c.analysing, "analysing"),
        (c.done, "done"),
        (c.error, "failed"),
        (c.unwritten, "unsaved"),
    ] {
        if n > 0 {
            parts.push(format!("{n} {word}"));
        }
    }
    parts.join(" · ")
}

/// `hh:mm:ss` since furi started.
pub fn clock(d: std::time::Duration) -> String {
    let s = d.as_secs();
    format!("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// The status line: the folder, a furi.toml that cannot be used, the watcher's mode,
/// the counts, the last event; each shortened, never cut, in that order of need (the
/// last event alone may be cut at its end; `d` shows a furi.toml error whole).
fn status_line(app: &App, width: u16) -> Paragraph<'static> {
    let width = width as usize;
    let sep = Span::styled(" │ ", Style::new().fg(Color::DarkGray));
    let mode = match &app.mode {
        None => "starting".to_string(),
        Some(m @ WatcherMode::Native) | Some(m @ WatcherMode::Polling { .. }) => m.label(),
    };
    let counts = app.sessions.counts();
    let long_counts = counts_text(&counts, false);
    let help = " ? help ";
    // The folder gets what the fixed parts leave, a third of the line at most.
    let fixed = long_counts.chars().count() + mode.chars().count() + 2 * 3 + help.len();
    let dir_room = (width.saturating_sub(fixed)).clamp(8, (width / 3).max(8));
    let dir = cut_middle(&app.dir_label, dir_room);
    let dir_len = dir.chars().count();
    let mut spans = vec![Span::styled(
        format!(" {dir} "),
        Style::new().add_modifier(Modifier::BOLD),
    )];
    // A furi.toml that cannot be used matters most: it comes first, ahead of the counts.
    if let Some(e) = &app.config_error {
        spans.push(sep.clone());
        let room = width.saturating_sub(fixed + dir_len + 2 + 3);
        let text = if e.chars().count() <= room {
            e.clone()
        } else if room >= 38 {
            "furi.toml cannot be used: defaults (d)".to_string()
        } else {
            "furi.toml! (d)".to_string()
        };
        spans.push(Span::styled(text, Style::new().fg(Color::Red)));
    }
    let used = |spans: &[Span]| spans.iter().map(|s| s.width()).sum::<usize>();
    let counts_text =
        if used(&spans) + 6 + mode.chars().count() + long_counts.chars().count() <= width {
            long_counts
        } else {
            counts_text(&counts, true)
        };
    spans.extend([
        sep.clone(),
        Span::raw(mode),
        sep.clone(),
        Span::raw(counts_text),
    ]);
    let mut with_help = used(&spans) + help.len() <= width;
    if let Some(e) = app
        .last_event
        .as_ref()
        .filter(|_| app.config_error.is_none())
    {
        let text_len = clock(e.at).len() + 1 + e.text.chars().count();
        // The last event whole rather than the help badge (`?` works without it).
        if with_help && used(&spans) + 3 + text_len + help.len() + 1 > width {
            with_help = false;
        }
        let room = width
            .saturating_sub(used(&spans) + 3)
            .saturating_sub(if with_help { help.len() + 1 } else { 0 });
        if room >= 12 {
            spans.push(sep.clone());
            let style = if e.problem {
                Style::new().fg(Color::Red)
            } else {
                Style::new()
            };
            let text = format!("{} {}", clock(e.at), e.text);
            let text = if text.chars().count() > room {
                format!("{}…", text.chars().take(room - 1).collect::<String>())
            } else {
                text
            };
            spans.push(Span::styled(text, style));
        }
    }
    let taken = used(&spans);
    if with_help && taken + help.len() <= width {
        spans.push(Span::raw(" ".repeat(width - taken - help.len())));
        spans.push(Span::styled(
            help,
            Style::new().fg(Color::Black).bg(Color::DarkGray),
        ));
    }
    Paragraph::new(Line::from(spans)).style(Style::new().bg(Color::Reset))
}

const HELP: &[(&str, &str)] = &[
    ("↑ ↓  j k", "move in the focused pane"),
    ("Tab  S-Tab", "next / previous pane"),
    ("Enter", "open: sessions → furi → angles"),
    ("[  ]", "previous / next furi"),
    ("← →  h l", "move along the furi (cursor, stick figure)"),
    ("a  A  w", "next / previous angles; worst first"),
    ("v  z", "detail pane: angles, tempo, figure; full screen"),
    ("/  Esc", "filter: story, student, take, status"),
    ("s  e", "sort by newest, score, name; errors first"),
    ("d", "details: options, sources, warnings, quality"),
    ("H", "history: this student's takes"),
    ("PgUp PgDn g G", "scroll the sessions"),
    ("r", "analyse the selected session again"),
    ("p", "write the selected session's page (HTML)"),
    ("?", "this help (any key closes it)"),
    ("q  Ctrl-C", "quit"),
];

fn draw_help(frame: &mut Frame, area: Rect) {
    let width = 64.min(area.width.saturating_sub(2));
    let height = (HELP.len() as u16 + 5).min(area.height.saturating_sub(2));
    let popup = Rect {
        x: area.x + (area.width.saturating_sub(width)) / 2,
        y: area.y + (area.height.saturating_sub(height)) / 2,
        width,
        height,
    };
    let mut lines: Vec<Line> = HELP
        .iter()
        .map(|(k, what)| {
            Line::from(vec![
                Span::styled(format!(" {k:<14}"), Style::new().fg(Color::Cyan)),
                Span::raw(*what),
            ])
        })
        .collect();
    lines.push(Line::raw(""));
    lines.push(Line::styled(
        " !N on a row: N warnings (d lists them).",
        Style::new().fg(Color::DarkGray),
    ));
    lines.push(Line::styled(
        " Reports: DIR/reports/<story>/<session>.json, .csv and .html",
        Style::new().fg(Color::DarkGray),
    ));
    frame.render_widget(Clear, popup);
    frame.render_widget(
        Paragraph::new(lines)
            .block(pane_block(" furi · keys ", true))
            .wrap(Wrap { trim: false }),
        popup,
    );
}
