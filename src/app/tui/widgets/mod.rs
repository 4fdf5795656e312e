//! The panes, each drawn from the state alone.

pub mod band;
pub mod details;
pub mod figure;
pub mod furi_table;
pub mod history;
pub mod sessions_table;
pub mod tempo;
pub mod timeline;
pub mod traces;

use furi_core::grade::Grade;
use ratatui::style::{Color, Style};

/// Colours of successive furi (timeline spans, figure titles).
pub const PALETTE: [Color; 6] = [
    Color::Cyan,
    Color::Magenta,
    Color::Green,
    Color::Yellow,
    Color::Blue,
    Color::LightRed,
];

pub const STUDENT: Color = Color::Cyan;
pub const TEACHER: Color = Color::Yellow;

/// Seconds as `m:ss.s` from a minute on, else `s.s s`.
pub fn duration(s: f64) -> String {
    if !s.is_finite() {
        return "-".into();
    }
    if s >= 60.0 {
        let m = (s / 60.0).floor();
        format!("{}:{:04.1}", m as u64, s - m * 60.0)
    } else {
        format!("{s:.1}s")
    }
}

/// A signed number with its sign always shown; a value that rounds to zero is
/// `+0.00`, never `-0.00`.
pub fn signed(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let text = format!("{v:+.decimals$}");
    if text[1..].chars().all(|c| c == '0' || c == '.') {
        format!("+{}", &text[1..])
    } else {
        text
    }
}

/// A signed number in at most `width` characters: as many decimals as fit (at most
/// `decimals`), rounded, never cut; `suffix` (`%`, `s`) kept. `-` when even the
/// whole number does not fit.
pub fn signed_fit(v: f64, decimals: usize, suffix: &str, width: usize) -> String {
    (0..=decimals)
        .rev()
        .map(|d| format!("{}{suffix}", signed(v, d)))
        .find(|t| t.chars().count() <= width)
        .unwrap_or_else(|| "-".into())
}

/// A number in at most `width` characters, as many decimals as fit (at most
/// `decimals`), rounded, never cut.
pub fn fixed_fit(v: f64, decimals: usize, width: usize) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    (0..=decimals)
        .rev()
        .map(|d| {
            let t = format!("{v:.d$}");
            // -0.0 is 0.0.
            if t.starts_with('-') && t[1..].chars().all(|c| c == '0' || c == '.') {
                t[1..].to_string()
            } else {
                t
            }
        })
        .find(|t| t.chars().count() <= width)
        .unwrap_or_else(|| "-".into())
}

/// Text in `width` columns: whole if it fits, else cut in the middle with an
/// ellipsis, so that both ends (a take's number, an angle's `_elev`) still show.
pub fn cut_middle(text: &str, width: usize) -> String {
    let n = text.chars().count();
    if n <= width {
        return text.to_string();
    }
    if width <= 1 {
        return "…".chars().take(width).collect();
    }
    let keep = width - 1;
    let tail = keep / 2 + keep % 2;
    let head = keep - tail;
    let chars: Vec<char> = text.chars().collect();
    let mut out: String = chars[..head].iter().collect();
    out.push('…');
    out.extend(&chars[n - tail..]);
    out
}

/// Text broken into lines of at most `width` columns at spaces (a word longer than
/// the line is broken where it must be).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let (n, w) = (line.chars().count(), word.chars().count());
        if n > 0 && n + 1 + w > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
        while line.chars().count() > width {
            let head: String = line.chars().take(width).collect();
            line = line.chars().skip(width).collect();
            lines.push(head);
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// A whole-screen view: its lines in a frame, scrolled by `scroll` rows at most as
/// far as the last line.
pub fn render_view(
    frame: &mut ratatui::Frame,
    area: ratatui::layout::Rect,
    block: ratatui::widgets::Block<'static>,
    lines: Vec<ratatui::text::Line<'static>>,
    scroll: u16,
) {
    let inner_height = area.height.saturating_sub(2);
    let scroll = scroll.min((lines.len() as u16).saturating_sub(inner_height));
    frame.render_widget(
        ratatui::widgets::Paragraph::new(lines)
            .block(block)
            .scroll((scroll, 0)),
        area,
    );
}

/// The colour of a furi: by its place in the story, so that a furi danced twice
/// has one colour.
pub fn furi_colour(report: &furi_core::report::Report, name: &str) -> Color {
    let mut names: Vec<&str> = Vec::new();
    for r in &report.story.references {
        if !names.contains(&r.name.as_str()) {
            names.push(&r.name);
        }
    }
    let index = names
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| report.furi.iter().position(|f| f.name == name).unwrap_or(0));
    PALETTE[index % PALETTE.len()]
}

/// The colour of a grade (thresholds in [`furi_core::grade`]).
fn grade_style(grade: Grade) -> Style {
    Style::new().fg(match grade {
        Grade::Good => Color::Green,
        Grade::Fair => Color::Yellow,
        Grade::Poor => Color::Red,
        Grade::Unknown => Color::DarkGray,
    })
}

/// How a duration difference is coloured: within 5 % green, 15 % yellow, beyond red.
pub fn diff_style(pct: f64) -> Style {
    grade_style(Grade::of_duration_pct(pct))
}

/// A score 0..100: 80 and more green, 60 and more yellow, below red.
pub fn score_style(score: f64) -> Style {
    grade_style(Grade::of_score(score))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_durations_and_signs() {
        assert_eq!(duration(12.345), "12.3s");
        assert_eq!(duration(62.34), "1:02.3");
        assert_eq!(duration(f64::NAN), "-");
        assert_eq!(signed(0.5, 2), "+0.50");
        assert_eq!(signed(-3.0, 1), "-3.0");
        assert_eq!(signed(-0.0004, 2), "+0.00");
        assert_eq!(signed(-0.004, 2), "+0.00");
        assert_eq!(signed(-0.006, 2), "-0.01");
        assert_eq!(signed_fit(0.567, 3, "", 5), "+0.57");
        assert_eq!(signed_fit(14.1, 1, "%", 6), "+14.1%");
        assert_eq!(signed_fit(14.1, 1, "%", 5), "+14%");
        assert_eq!(signed_fit(1234.0, 1, "%", 4), "-");
        assert_eq!(fixed_fit(17.905, 2, 5), "17.91");
        assert_eq!(fixed_fit(117.905, 2, 5), "117.9");
        assert_eq!(cut_middle("r_forearm_plane_elev", 16), "r_forea…ane_elev");
        assert_eq!(cut_middle("take1.csv", 9), "take1.csv");
        assert_eq!(
            wrap("waist triangle missing at 5.0-11.7 s", 16),
            ["waist triangle", "missing at", "5.0-11.7 s"]
        );
        assert_eq!(cut_middle("student1-take1.csv", 10), "stud…1.csv");
        assert_eq!(diff_style(-20.0), Style::new().fg(Color::Red));
        assert_eq!(diff_style(4.0), Style::new().fg(Color::Green));
    }
}
