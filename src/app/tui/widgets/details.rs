//! The details view (`d`): everything about the selected session that the panes
//! have no room for. The options in effect and where they come from (a furi.toml
//! that cannot be used, whole), the marker set and the vertical axis with the rule
//! that decided each, how each teacher span was set, the warnings, the gaps, and
//! per furi the share of its samples that gap filling made up or that are missing.

use super::sessions_table::status_cell;
use super::{duration, signed, wrap};
use crate::app::sessions::{Session, Status};
use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use furi_core::analysis::Options;
use furi_core::report::Report;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};

const KEY_WIDTH: usize = 12;

fn heading(text: impl Into<String>) -> Line<'static> {
    Line::styled(
        text.into(),
        Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED),
    )
}

fn item(key: &str, value: impl Into<String>) -> Line<'static> {
    Line::from(vec![
        Span::styled(
            format!("  {key:<KEY_WIDTH$}"),
            Style::new().fg(Color::DarkGray),
        ),
        Span::raw(value.into()),
    ])
}

/// A list item wrapped to `width`, its lines after the first under its text.
fn bullet(text: &str, style: Style, width: usize, out: &mut Vec<Line<'static>>) {
    for (i, line) in wrap(text, width.saturating_sub(4)).into_iter().enumerate() {
        let lead = if i == 0 { "  - " } else { "    " };
        out.push(Line::from(vec![Span::raw(lead), Span::styled(line, style)]));
    }
}

/// A paragraph indented by four, wrapped to `width`.
fn indented(text: &str, style: Style, width: usize, out: &mut Vec<Line<'static>>) {
    for line in wrap(text, width.saturating_sub(4)) {
        out.push(Line::styled(format!("    {line}"), style));
    }
}

fn seconds(s: f64) -> String {
    format!("{s:.2} s")
}

/// The options in effect for new analyses, and where they come from.
fn options_lines(app: &App, report: Option<&Report>, width: usize, out: &mut Vec<Line<'static>>) {
    let o: &Options = app.sessions.options();
    out.push(heading(format!(
        "Options in effect ({})",
        app.options_source()
    )));
    let criterion = match report {
        Some(r) if r.method.criterion != o.criterion.name() => format!(
            "{} (this report was made with {}: r analyses it again)",
            o.criterion.name(),
            r.method.criterion
        ),
        _ => o.criterion.name().to_string(),
    };
    out.push(item("criterion", criterion));
    out.push(item(
        "markers",
        match &o.markers {
            Some(m) => format!("{} (given)", m.name),
            None => "the preset that fits the labels, else paper32".into(),
        },
    ));
    out.push(item(
        "up",
        match o.up {
            Some(up) => format!("{up} (given)"),
            None => "y for furi CSV, else detected".into(),
        },
    ));
    out.push(item(
        "standing",
        format!(
            "{} · max gap {} · low-pass {}",
            seconds(o.standing.0),
            seconds(o.max_gap.0),
            o.lowpass_hz.map_or("off".into(), |hz| format!("{hz} Hz"))
        ),
    ));
    out.push(item(
        "settle",
        format!(
            "{} (a file left alone this long after writing is complete)",
            seconds(app.sessions.settle().as_secs_f64())
        ),
    ));
    out.push(item("terminal", app.colors.name()));
    if let Some(e) = &app.config_error {
        out.push(item("furi.toml", "cannot be used, the defaults are:"));
        indented(e, Style::new().fg(Color::Red), width, out);
    }
}

fn session_lines(app: &App, s: &Session, width: usize, out: &mut Vec<Line<'static>>) {
    let layout = app.sessions.layout();
    out.push(heading("Session"));
    out.push(item("file", layout.display(&s.path)));
    let mut status = vec![Span::styled(
        format!("  {:<KEY_WIDTH$}", "status"),
        Style::new().fg(Color::DarkGray),
    )];
    status.extend(status_cell(s).spans);
    out.push(Line::from(status));
    if let Status::Error(reason) = &s.status {
        out.push(item("error", ""));
        indented(reason, Style::new().fg(Color::Red), width, out);
    }
    let Some(r) = &s.report else {
        return;
    };
    let paths = app.sessions.report_paths(s, r);
    out.push(item("report", layout.display(&paths.json)));
    out.push(item(
        "recording",
        format!(
            "{} · {} Hz · {} frames · {}{}",
            r.session.format,
            trim_rate(r.session.rate_hz),
            r.session.frames,
            duration(r.session.duration_s),
            if r.session.markers > 0 {
                format!(" · {} markers", r.session.markers)
            } else {
                String::new()
            }
        ),
    ));
    out.push(item(
        "marker set",
        with_source(&r.session.marker_set, &r.session.marker_set_source),
    ));
    out.push(item(
        "up axis",
        with_source(&r.session.up, &r.session.up_source),
    ));
    out.push(item(
        "result",
        format!(
            "{}/{} found · score {:.1} · Σ{} s",
            r.summary.furi_found,
            r.summary.furi_expected,
            r.summary.score,
            signed(r.summary.total_duration_diff_s, 2)
        ),
    ));
}

/// A rate as the file gives it, without float noise: `65.036 Hz`, `120 Hz`.
pub fn trim_rate(hz: f64) -> String {
    let text = format!("{hz:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn with_source(value: &str, source: &str) -> String {
    if source.is_empty() {
        value.to_string()
    } else {
        format!("{value} ({source})")
    }
}

fn teacher_lines(app: &App, r: &Report, out: &mut Vec<Line<'static>>) {
    let layout = app.sessions.layout();
    out.push(heading(format!(
        "Teacher spans (story {}, {})",
        r.story.name,
        layout.display(&layout.story_dir(&r.story.name))
    )));
    let width = r
        .story
        .references
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(4);
    for f in &r.story.references {
        let by = match f.trimmed_by.as_str() {
            "motion" => "the motion rule",
            other => other,
        };
        out.push(Line::raw(format!(
            "  {:<width$}  {:.2}-{:.2} s ({:.2} s) set by {by}",
            f.name, f.start_s, f.end_s, f.duration_s
        )));
    }
}

fn warning_lines(r: &Report, width: usize, out: &mut Vec<Line<'static>>) {
    out.push(heading(format!("Warnings ({})", r.warnings.len())));
    if r.warnings.is_empty() {
        out.push(Line::raw("  none"));
    }
    for w in &r.warnings {
        bullet(w, Style::new().fg(Color::Yellow), width, out);
    }
}

fn gap_lines(r: &Report, out: &mut Vec<Line<'static>>) {
    let gaps = &r.session.gaps;
    out.push(heading(format!("Gaps ({} markers)", gaps.len())));
    if gaps.is_empty() {
        out.push(Line::raw("  none: every marker seen in every frame"));
    }
    for g in gaps {
        out.push(Line::raw(format!(
            "  {:<8} {} samples filled ({}), {} frames left missing",
            g.marker, g.filled, g.method, g.unfilled_frames
        )));
    }
}

fn quality_lines(r: &Report, width: usize, out: &mut Vec<Line<'static>>) {
    out.push(heading("Data quality per furi (share of its samples)"));
    let name_width = r
        .furi
        .iter()
        .map(|f| f.name.chars().count())
        .max()
        .unwrap_or(4);
    let pct = |v: f64| format!("{:.1}%", v * 100.0);
    for f in &r.furi {
        let text = if !f.present {
            "absent".to_string()
        } else {
            match r.quality(f) {
                None => "not in this report (made before furi kept the gaps' places)".into(),
                Some(q) => {
                    // The marker most made up or missing, by the share of the furi's
                    // frames.
                    let worst = q
                        .worst
                        .map(|(m, filled, missing)| {
                            let parts: Vec<String> = [(filled, "filled"), (missing, "missing")]
                                .into_iter()
                                .filter(|(v, _)| *v > 0.0)
                                .map(|(v, what)| format!("{} {what}", pct(v)))
                                .collect();
                            format!(" · most: marker {m}, {}", parts.join(", "))
                        })
                        .unwrap_or_default();
                    // The angles the score weighs less for it, by name.
                    let flagged: Vec<String> = f
                        .data_quality
                        .flagged()
                        .map(|a| format!("{} {}", a.name, pct(a.rigid_share + a.spline_share)))
                        .collect();
                    let flagged = if flagged.is_empty() {
                        String::new()
                    } else {
                        format!(" · angles mostly filled: {}", flagged.join(", "))
                    };
                    format!(
                        "filled {} · missing {}{worst}{flagged}",
                        pct(q.filled),
                        pct(q.missing)
                    )
                }
            }
        };
        let lead = name_width + 4;
        for (i, line) in wrap(&text, width.saturating_sub(lead))
            .into_iter()
            .enumerate()
        {
            let name = if i == 0 { f.name.as_str() } else { "" };
            out.push(Line::raw(format!("  {name:<name_width$}  {line}")));
        }
    }
}

/// Every line of the view for the selected session, `width` columns wide.
pub fn lines(app: &App, width: usize) -> Vec<Line<'static>> {
    let mut out = Vec::new();
    let Some(s) = app.selected_session() else {
        out.push(Line::raw("No session selected."));
        out.push(Line::raw(""));
        options_lines(app, None, width, &mut out);
        return out;
    };
    session_lines(app, s, width, &mut out);
    out.push(Line::raw(""));
    options_lines(app, s.report.as_deref(), width, &mut out);
    if let Some(r) = &s.report {
        out.push(Line::raw(""));
        warning_lines(r, width, &mut out);
        out.push(Line::raw(""));
        teacher_lines(app, r, &mut out);
        out.push(Line::raw(""));
        gap_lines(r, &mut out);
        out.push(Line::raw(""));
        quality_lines(r, width, &mut out);
    }
    out
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let name = app
        .selected_session()
        .map(|s| format!(" {} ", s.name))
        .unwrap_or_default();
    let block = pane_block(" Details · d or Esc closes · j k scroll ", true)
        .title(Line::from(name).right_aligned());
    let lines = lines(app, area.width.saturating_sub(2) as usize);
    super::render_view(frame, area, block, lines, app.view_scroll);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_without_float_noise() {
        assert_eq!(trim_rate(65.03642272949219), "65.036");
        assert_eq!(trim_rate(120.0), "120");
        assert_eq!(trim_rate(59.94), "59.94");
    }
}
