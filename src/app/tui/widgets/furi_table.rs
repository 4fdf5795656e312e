//! The furi table of the selected session: where each furi is, how long against the
//! teacher, the matching cost, presence with its confidence, and the score.
//!
//! Every column has the width its numbers need; when the pane is narrow whole
//! columns go (the cost, then the index, then the teacher's duration) and numbers
//! are rounded to fit, never cut: `+0.567` becomes `+0.57`, `+14.1%` `+14%`.

use super::{cut_middle, diff_style, fixed_fit, score_style, signed, signed_fit};
use crate::app::sessions::Status;
use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use furi_core::report::FuriResult;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, TableState, Wrap};

/// A confidence 0..1 in three characters: `.93`, `1.0`.
fn confidence(c: f64) -> String {
    if !c.is_finite() {
        "  -".into()
    } else if c >= 0.995 {
        "1.0".into()
    } else {
        format!(".{:02}", (c.max(0.0) * 100.0).round() as u32)
    }
}

/// Which columns there is room for, and their widths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Columns {
    index: bool,
    name: usize,
    time: usize,
    teacher: bool,
    diff_s: usize,
    diff_pct: usize,
    cost: bool,
}

const DUR: usize = 5;
const COST: usize = 5;
const CONF: usize = 4;
const SCORE: usize = 5;
/// "absent" goes in the start column.
const START_MIN: usize = 6;

impl Columns {
    fn width(&self) -> usize {
        let widths = [
            self.index.then_some(2),
            Some(self.name),
            Some(self.time.max(START_MIN)),
            Some(self.time),
            Some(DUR),
            self.teacher.then_some(DUR),
            Some(self.diff_s),
            Some(self.diff_pct),
            self.cost.then_some(COST),
            Some(CONF),
            Some(SCORE),
        ];
        let shown: Vec<usize> = widths.into_iter().flatten().collect();
        shown.iter().sum::<usize>() + shown.len() - 1
    }

    /// The most that fits `inner` columns: the name whole if it can be, then the cost,
    /// the index and the teacher's duration go, then the differences narrow, and only
    /// then is the name cut (never under six).
    fn fit(inner: usize, longest_name: usize, time: usize) -> Columns {
        let mut c = Columns {
            index: true,
            name: longest_name.max(4),
            time,
            teacher: true,
            diff_s: 6,
            diff_pct: 6,
            cost: true,
        };
        let steps: [fn(&mut Columns); 5] = [
            |c| c.cost = false,
            |c| c.index = false,
            |c| c.teacher = false,
            |c| c.diff_pct = 5,
            |c| c.diff_s = 5,
        ];
        for step in steps {
            if c.width() <= inner {
                break;
            }
            step(&mut c);
        }
        if c.width() > inner {
            let over = c.width() - inner;
            c.name = c.name.saturating_sub(over).max(6);
        }
        c
    }
}

/// The data-quality mark: `◐N` where N angles are mostly filled (flagged), `·`
/// where none is.
const DATA: usize = 4;

fn data_cell(f: &FuriResult) -> Cell<'static> {
    let flagged = f.data_quality.flagged().count();
    if !f.present {
        Cell::from("")
    } else if flagged > 0 {
        Cell::from(Span::styled(
            format!("◐{flagged}"),
            Style::new().fg(Color::Yellow),
        ))
    } else {
        Cell::from(Span::styled("·", Style::new().fg(Color::DarkGray)))
    }
}

fn row(i: usize, f: &FuriResult, c: &Columns, data: bool) -> Row<'static> {
    let dim = Style::new().fg(Color::DarkGray);
    let presence = if f.present {
        Span::styled(
            format!("✓{}", confidence(f.confidence)),
            Style::new().fg(Color::Green),
        )
    } else {
        Span::styled(
            format!("✗{}", confidence(f.confidence)),
            Style::new().fg(Color::Red),
        )
    };
    let mut cells = Vec::new();
    if c.index {
        cells.push(Cell::from(format!("{}", i + 1)));
    }
    cells.push(Cell::from(cut_middle(&f.name, c.name)));
    let time = |v: f64| Cell::from(fixed_fit(v, 2, c.time));
    if f.present {
        cells.extend([
            Cell::from(fixed_fit(f.start_s, 2, c.time.max(START_MIN))),
            time(f.end_s),
            Cell::from(fixed_fit(f.duration_s, 2, DUR)),
        ]);
        if c.teacher {
            cells.push(Cell::from(fixed_fit(f.teacher_duration_s, 2, DUR)));
        }
        let style = diff_style(f.duration_diff_pct);
        cells.extend([
            Cell::from(Span::styled(
                signed_fit(f.duration_diff_s, 2, "", c.diff_s),
                style,
            )),
            Cell::from(Span::styled(
                signed_fit(f.duration_diff_pct, 1, "%", c.diff_pct),
                style,
            )),
        ]);
        if c.cost {
            cells.push(Cell::from(fixed_fit(f.cost, 3, COST)));
        }
        cells.push(Cell::from(presence));
        cells.push(Cell::from(Span::styled(
            fixed_fit(f.score, 1, SCORE),
            score_style(f.score),
        )));
    } else {
        cells.extend([
            Cell::from(Span::styled("absent", Style::new().fg(Color::Red))),
            Cell::from(""),
            Cell::from(""),
        ]);
        if c.teacher {
            cells.push(Cell::from(Span::styled(
                fixed_fit(f.teacher_duration_s, 2, DUR),
                dim,
            )));
        }
        cells.extend([Cell::from(""), Cell::from("")]);
        if c.cost {
            cells.push(Cell::from(Span::styled(fixed_fit(f.cost, 3, COST), dim)));
        }
        cells.push(Cell::from(presence));
        cells.push(Cell::from(Span::styled("-", dim)));
    }
    if data {
        cells.push(data_cell(f));
    }
    Row::new(cells)
}

/// What the pane says when there is no report: why.
fn no_report_text(app: &App) -> (String, Style) {
    let dim = Style::new().fg(Color::DarkGray);
    match app.selected_session().map(|s| &s.status) {
        None => ("No session selected.".into(), dim),
        Some(Status::Error(_)) => (
            "No furi: the session could not be analysed (the reason is above; d shows it whole)."
                .into(),
            Style::new().fg(Color::Red),
        ),
        Some(Status::Waiting) => ("No furi yet: the file is still being written.".into(), dim),
        Some(_) => ("No furi until the session is analysed.".into(), dim),
    }
}

pub fn render(app: &App, frame: &mut Frame, area: Rect, focused: bool) {
    let block = pane_block(" Furi ", focused);
    let Some(report) = app.selected_report() else {
        let (text, style) = no_report_text(app);
        frame.render_widget(
            Paragraph::new(Line::styled(text, style))
                .wrap(Wrap { trim: true })
                .block(block),
            area,
        );
        return;
    };
    let s = &report.summary;
    let block = block.title(
        Line::from(format!(
            " {}/{} found · score {:.1} · Σ{}s ",
            s.furi_found,
            s.furi_expected,
            s.score,
            signed(s.total_duration_diff_s, 2)
        ))
        .right_aligned(),
    );
    let inner = area.width.saturating_sub(2) as usize;
    let longest = report
        .furi
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(4);
    // Times take six characters from 100 s on, else five.
    let time = if report.furi.iter().any(|f| f.end_s >= 99.995) {
        6
    } else {
        5
    };
    let c = Columns::fit(inner, longest, time);
    let mut header = Vec::new();
    let mut widths = Vec::new();
    let mut col = |name: &'static str, width: usize| {
        header.push(name);
        widths.push(Constraint::Length(width as u16));
    };
    if c.index {
        col("#", 2);
    }
    col("furi", c.name);
    col("start", c.time.max(START_MIN));
    col("end", c.time);
    col("dur", DUR);
    if c.teacher {
        col("tchr", DUR);
    }
    col("Δs", c.diff_s);
    col("Δ%", c.diff_pct);
    if c.cost {
        col("cost", COST);
    }
    col("conf", CONF);
    col("score", SCORE);
    // Reports made before the per-angle quality have no column for it.
    let data = report
        .furi
        .iter()
        .any(|f| !f.data_quality.angle_quality.is_empty())
        && c.width() + 1 + DATA <= inner;
    if data {
        col("data", DATA);
    }
    let rows: Vec<Row> = report
        .furi
        .iter()
        .enumerate()
        .map(|(i, f)| row(i, f, &c, data))
        .collect();
    let highlight = if focused {
        Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
    } else {
        Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED)
    };
    let table = Table::new(rows, widths)
        .header(
            Row::new(header)
                .style(Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED)),
        )
        .block(block)
        .row_highlight_style(highlight)
        .column_spacing(1);
    let mut state = TableState::default().with_selected(Some(app.furi));
    frame.render_stateful_widget(table, area, &mut state);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_go_before_numbers_are_cut() {
        let wide = Columns::fit(110, 9, 5);
        assert!(wide.cost && wide.index && wide.teacher);
        assert_eq!(wide.name, 9);
        let c = Columns::fit(56, 9, 5);
        assert!(!c.cost && !c.index);
        assert!(c.width() <= 56, "{c:?}");
        let narrow = Columns::fit(44, 16, 5);
        assert!(narrow.width() <= 44 || narrow.name == 6, "{narrow:?}");
        assert!(narrow.diff_s >= 5 && narrow.diff_pct >= 5);
    }
}
