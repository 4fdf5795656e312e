//! The history view (`H`): the selected session's student across their takes of the
//! story (the name before `take<N>`, or furi.toml's `[students] pattern`), in take
//! order (folder, then take number). A table of the takes, then per furi three
//! sparklines over the takes: the score, the duration difference and the mean tempo,
//! each with its first and last value; `·` where the furi was absent.

use super::{cut_middle, signed};
use crate::app::sessions::Session;
use crate::app::tui::listing::take_of;
use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use furi_core::figures::takes::{best_instance, tempo_summary};
use furi_core::report::{FuriResult, Report};
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};

/// One take of the student: its label and report.
struct Take<'a> {
    label: String,
    session: &'a Session,
    report: &'a Report,
}

/// The student's takes of the selected session's story, in take order.
fn takes(app: &App) -> Option<(String, String, Vec<Take<'_>>)> {
    let selected = app.selected_session()?;
    let story = selected.story()?.to_string();
    let pattern = app.sessions.student_pattern();
    let student = take_of(selected, pattern).student;
    let mut takes: Vec<(String, Option<u64>, Take)> = app
        .sessions
        .sorted()
        .into_iter()
        .filter(|s| s.story() == Some(story.as_str()))
        .filter(|s| take_of(s, pattern).student == student)
        .filter_map(|s| {
            let report = s.report.as_deref()?;
            let name = take_of(s, pattern);
            let folder = s
                .name
                .rsplit_once('/')
                .map(|(f, _)| f.trim_start_matches(story.as_str()).trim_start_matches('/'))
                .unwrap_or("")
                .to_string();
            let label = if folder.is_empty() {
                name.take.clone()
            } else {
                format!("{folder}/{}", name.take)
            };
            Some((
                folder,
                name.number(),
                Take {
                    label,
                    session: s,
                    report,
                },
            ))
        })
        .collect();
    takes.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    Some((student, story, takes.into_iter().map(|t| t.2).collect()))
}

const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];

/// The least span of a sparkline's scale (score points, percent): a change of one
/// point between takes stays a small step.
const MIN_SPAN: f64 = 10.0;

/// Values as a one-row sparkline on their own scale, at least [`MIN_SPAN`] tall
/// around their middle (`·` for none).
pub fn sparkline(values: &[Option<f64>]) -> String {
    let known: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let lo = known.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = known.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mid = (lo + hi) / 2.0;
    let half = ((hi - lo) / 2.0).max(MIN_SPAN / 2.0);
    let (lo, hi) = (mid - half, mid + half);
    values
        .iter()
        .map(|v| match v.filter(|v| v.is_finite()) {
            None => '·',
            Some(v) => BARS[(((v - lo) / (hi - lo)) * 7.0).round().clamp(0.0, 7.0) as usize],
        })
        .collect()
}

/// `first→last` of the values there are.
fn ends(values: &[Option<f64>], show: impl Fn(f64) -> String) -> String {
    let known: Vec<f64> = values.iter().flatten().copied().collect();
    match (known.first(), known.last()) {
        (Some(a), Some(b)) if known.len() > 1 => format!("{}→{}", show(*a), show(*b)),
        (Some(a), _) => show(*a),
        _ => "-".into(),
    }
}

fn furi_names(takes: &[Take]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for t in takes {
        for r in &t.report.story.references {
            if !names.contains(&r.name) {
                names.push(r.name.clone());
            }
        }
    }
    names
}

/// Every line of the view, `width` columns wide.
pub fn lines(app: &App, width: usize) -> Vec<Line<'static>> {
    let bold = Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED);
    let dim = Style::new().fg(Color::DarkGray);
    let Some((student, story, takes)) = takes(app) else {
        return vec![Line::styled(
            "No history: select a session of a known story.",
            dim,
        )];
    };
    let who = if student.is_empty() {
        "takes without a student's name".to_string()
    } else {
        format!("student {student}")
    };
    let mut out = vec![Line::styled(
        format!("{who} · story {story} · {} takes analysed", takes.len()),
        bold,
    )];
    if takes.is_empty() {
        out.push(Line::styled("None of their takes is analysed yet.", dim));
        return out;
    }
    let label_width = takes
        .iter()
        .map(|t| t.label.chars().count())
        .max()
        .unwrap_or(4)
        .max(4);
    out.push(Line::styled(
        format!("  {:<label_width$}  score  found  Σ Δs      file", "take"),
        dim,
    ));
    let selected = app.selected.as_deref();
    for t in &takes {
        let s = &t.report.summary;
        let mark = if Some(t.session.path.as_path()) == selected {
            "▶ "
        } else {
            "  "
        };
        let line = format!(
            "{mark}{:<label_width$}  {:>5.1}  {:>2}/{:<2}  {:<8}  {}",
            t.label,
            s.score,
            s.furi_found,
            s.furi_expected,
            format!("{}s", signed(s.total_duration_diff_s, 2)),
            t.session.name
        );
        let style = if mark == "▶ " {
            Style::new().add_modifier(Modifier::BOLD)
        } else {
            Style::new()
        };
        out.push(Line::styled(line, style));
    }
    out.push(Line::raw(""));
    out.push(Line::styled(
        "Per furi over the takes (first→last; · absent)",
        bold,
    ));
    let names = furi_names(&takes);
    let name_width = names
        .iter()
        .map(|n| n.chars().count())
        .max()
        .unwrap_or(4)
        .min(18);
    for name in names {
        let found: Vec<Option<&FuriResult>> = takes
            .iter()
            .map(|t| best_instance(t.report, &name))
            .collect();
        let score: Vec<Option<f64>> = found.iter().map(|f| f.map(|f| f.score)).collect();
        let diff: Vec<Option<f64>> = found
            .iter()
            .map(|f| f.map(|f| f.duration_diff_pct))
            .collect();
        let tempo: Vec<Option<f64>> = found
            .iter()
            .map(|f| f.and_then(tempo_summary).map(|(mean, _, _)| mean))
            .collect();
        let measures = [
            (
                "score",
                sparkline(&score),
                Color::Cyan,
                ends(&score, |v| format!("{v:.0}")),
            ),
            (
                "Δdur",
                sparkline(&diff),
                Color::Yellow,
                ends(&diff, |v| format!("{}%", signed(v, 0))),
            ),
            (
                "tempo",
                sparkline(&tempo),
                Color::Magenta,
                ends(&tempo, |v| format!("{}%", signed(v, 0))),
            ),
        ];
        let spans = |(what, line, colour, ends): &(&str, String, Color, String)| {
            vec![
                Span::styled(format!("  {what:<5} "), dim),
                Span::styled(line.clone(), Style::new().fg(*colour)),
                Span::raw(format!(" {ends:<11}")),
            ]
        };
        let name = Span::styled(
            format!("  {:<name_width$}", cut_middle(&name, name_width)),
            Style::new().add_modifier(Modifier::BOLD),
        );
        let one_line: Vec<Span> = std::iter::once(name.clone())
            .chain(measures.iter().flat_map(spans))
            .collect();
        if Line::from(one_line.clone()).width() <= width {
            out.push(Line::from(one_line));
        } else {
            // Too many takes for one line: a line per measure under the furi's name.
            out.push(Line::from(name));
            for m in &measures {
                let mut line = vec![Span::raw("  ")];
                line.extend(spans(m));
                out.push(Line::from(line));
            }
        }
    }
    out
}

pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let block = pane_block(" History · H or Esc closes · j k scroll ", true);
    let lines = lines(app, area.width.saturating_sub(2) as usize);
    super::render_view(frame, area, block, lines, app.view_scroll);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparklines_scale_to_their_values_and_mark_the_absent() {
        assert_eq!(
            sparkline(&[Some(0.0), Some(70.0), None, Some(35.0)]),
            "▁█·▅"
        );
        assert_eq!(sparkline(&[Some(5.0), Some(5.0)]), "▅▅");
        // Within the least span: small steps.
        assert_eq!(sparkline(&[Some(73.0), Some(74.0), Some(74.0)]), "▄▅▅");
        assert_eq!(sparkline(&[None]), "·");
    }
}
