//! The report pages: one self-contained HTML file per session (`<stem>.html` beside
//! its JSON and CSV) and one per student (all takes of a story), with inline SVG
//! figures ([`crate::figures`]) and inline CSS. No script, no network: a page opens
//! from the disk, mails as one file, and prints.
//!
//! The HTML is written with maud, which escapes every text it is given.

pub mod session;
pub mod student;

pub use session::{PageInput, failed_page, session_page};
pub use student::{StudentTake, student_page};

use crate::grade::Grade;
use maud::{DOCTYPE, Markup, PreEscaped, html};

/// The page's style: print-friendly, the grades' tints in the figures' palette
/// (bluish green, orange, vermillion), which read for colour-blind readers; every
/// graded cell also carries its number, so nothing is told by colour alone.
const CSS: &str = r#"
:root { --ink: #222; --muted: #666; --rule: #ddd; --blue: #0072B2; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", "DejaVu Sans", sans-serif;
  color: var(--ink); background: #fff; max-width: 1040px; margin: 0 auto; padding: 16px 20px 48px; }
h1 { font-size: 1.6em; margin: 0.2em 0 0.1em; }
h2 { font-size: 1.25em; border-bottom: 2px solid var(--rule); padding-bottom: 0.2em; margin: 1.8em 0 0.6em; }
h3 { font-size: 1.02em; margin: 1.2em 0 0.4em; }
p { margin: 0.3em 0 0.6em; }
a { color: var(--blue); }
.sub, .note { color: var(--muted); }
nav { margin: 0.6em 0 0; font-size: 0.92em; }
nav a { margin-right: 0.9em; white-space: nowrap; }
svg { max-width: 100%; height: auto; display: block; }
.grid { display: flex; flex-wrap: wrap; gap: 6px 10px; }
figure { margin: 0; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; margin: 0.3em 0 0.8em; }
th, td { padding: 3px 9px; text-align: right; border-bottom: 1px solid var(--rule); vertical-align: top; white-space: nowrap; }
th { font-weight: 600; border-bottom: 2px solid #bbb; }
th.l, td.l { text-align: left; }
td.good { background: #d7f0e7; }
td.fair { background: #fbeccb; }
td.poor { background: #f8dccb; font-weight: 600; }
td.absent { color: #b34700; font-weight: 600; }
.badge { display: inline-block; padding: 0 0.45em; border-radius: 4px; font-weight: 700; }
.badge.good { background: #d7f0e7; } .badge.fair { background: #fbeccb; } .badge.poor { background: #f8dccb; }
.headline { display: flex; align-items: baseline; gap: 1.2em; flex-wrap: wrap; }
.score { font-size: 1.9em; font-weight: 700; }
ul.warnings li { margin: 0.2em 0; }
details > summary { cursor: pointer; color: var(--blue); margin: 0.4em 0; }
dl.kv { display: grid; grid-template-columns: max-content 1fr; gap: 2px 14px; margin: 0.3em 0; }
dl.kv dt { color: var(--muted); } dl.kv dd { margin: 0; }
footer { margin-top: 2.5em; color: var(--muted); font-size: 0.9em; border-top: 1px solid var(--rule); padding-top: 0.6em; }
@media print {
  body { max-width: none; padding: 0; font-size: 11pt; }
  nav { display: none; }
  section.furi { break-before: page; }
  figure, table { break-inside: avoid; }
  a { color: inherit; text-decoration: none; }
}
"#;

/// A whole page around `body`.
fn document(title: &str, body: Markup) -> String {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                meta name="viewport" content="width=device-width, initial-scale=1";
                meta name="generator" content=(format!("furi {}", env!("CARGO_PKG_VERSION")));
                title { (title) }
                style { (PreEscaped(CSS)) }
            }
            body { (body) }
        }
    }
    .into_string()
}

/// An SVG figure, inline.
fn figure(svg: &str) -> Markup {
    html! { figure { (PreEscaped(svg)) } }
}

/// A number with its sign, never `-0.00`.
fn signed(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let scale = 10f64.powi(decimals as i32);
    let rounded = (v * scale).round() / scale;
    format!("{:+.decimals$}", rounded + 0.0)
}

fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        let scale = 10f64.powi(decimals as i32);
        format!("{:.decimals$}", (v * scale).round() / scale + 0.0)
    } else {
        "-".into()
    }
}

/// The class of a graded cell.
fn grade_class(grade: Grade) -> &'static str {
    grade.name()
}

/// A time since the Unix epoch as `YYYY-MM-DD HH:MM UTC`.
fn utc(unix_ms: i64) -> Option<String> {
    let t =
        time::OffsetDateTime::from_unix_timestamp_nanos(i128::from(unix_ms) * 1_000_000).ok()?;
    Some(format!(
        "{:04}-{:02}-{:02} {:02}:{:02} UTC",
        t.year(),
        u8::from(t.month()),
        t.day(),
        t.hour(),
        t.minute()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_their_sign_and_lose_negative_zero() {
        assert_eq!(signed(0.356, 2), "+0.36");
        assert_eq!(signed(-0.001, 2), "+0.00");
        assert_eq!(signed(-1.5, 1), "-1.5");
        assert_eq!(signed(f64::NAN, 1), "-");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(utc(0).as_deref(), Some("1970-01-01 00:00 UTC"));
        assert_eq!(
            utc(1_765_500_000_000).as_deref(),
            Some("2025-12-12 00:40 UTC")
        );
    }
}
