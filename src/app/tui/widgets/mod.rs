//! The panes, each drawn from the state alone.

pub mod figure;
pub mod furi_table;
pub mod sessions_table;
pub mod tempo;
pub mod timeline;
pub mod traces;

use crate::grade::Grade;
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

/// A signed number with its sign always shown.
pub fn signed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:+.decimals$}")
    } else {
        "-".into()
    }
}

/// The colour of a grade (thresholds in [`crate::grade`]).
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
        assert_eq!(diff_style(-20.0), Style::new().fg(Color::Red));
        assert_eq!(diff_style(4.0), Style::new().fg(Color::Green));
    }
}
