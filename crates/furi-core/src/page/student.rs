//! The page of one student: all takes of a story, in take order,
//! with the session score, a table of the takes (each linked to its own page), and
//! per furi the score, duration difference and tempo over the takes as small
//! multiples.

use super::{document, figure, fixed, grade_class, signed, utc};
use crate::figures::FigureError;
use crate::figures::takes::{self, Take};
use crate::grade::Grade;
use crate::report::Report;
use maud::html;

/// One take on a student's page.
#[derive(Clone, Debug)]
pub struct StudentTake<'a> {
    /// The take's name on the axes (`take2`, `day2/take1`).
    pub label: String,
    /// Its session page, relative to the student's page.
    pub href: String,
    pub report: &'a Report,
}

/// The story's furi over all takes, in story order (a take analysed against an
/// older teacher folder may name others).
fn furi_names(takes: &[StudentTake]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for t in takes.iter().rev() {
        for r in &t.report.story.references {
            if !names.contains(&r.name) {
                names.push(r.name.clone());
            }
        }
    }
    names
}

pub fn student_page(
    student: &str,
    story: &str,
    takes: &[StudentTake],
) -> Result<String, FigureError> {
    let who = if student.is_empty() {
        "Takes without a student's name".to_string()
    } else {
        format!("Student {student}")
    };
    let axis: Vec<Take> = takes
        .iter()
        .map(|t| Take {
            label: &t.label,
            report: t.report,
        })
        .collect();
    let session_scores = takes::draw(&takes::session_score_chart(&axis))?;
    let mut rows = Vec::new();
    for name in furi_names(takes) {
        let charts = [
            takes::score_chart(&axis, &name),
            takes::duration_chart(&axis, &name),
            takes::tempo_chart(&axis, &name),
        ];
        let mut svgs = Vec::with_capacity(charts.len());
        for c in &charts {
            svgs.push(takes::draw(c)?);
        }
        rows.push((name, svgs));
    }
    let body = html! {
        header {
            h1 { (who) " · " (story) }
            p.sub { (takes.len()) " take" @if takes.len() != 1 { "s" } ", in take order." }
            nav { @for (name, _) in &rows { a href=(format!("#{}", anchor(name))) { (name) } } }
        }
        section {
            h2 { "Takes" }
            (figure(&session_scores))
            table {
                thead { tr { th.l { "take" } th.l { "recorded" } th { "length s" } th { "found" } th { "Σ Δ s" } th { "score" } } }
                tbody {
                    @for t in takes {
                        @let r = t.report;
                        tr {
                            td.l { a href=(t.href) { (t.label) } }
                            td.l { (r.session.modified_unix_ms.and_then(utc).unwrap_or_default()) }
                            td { (fixed(r.session.duration_s, 1)) }
                            td { (r.summary.furi_found) "/" (r.summary.furi_expected) }
                            td { (signed(r.summary.total_duration_diff_s, 2)) }
                            td.(grade_class(Grade::of_score(r.summary.score))) { (fixed(r.summary.score, 1)) }
                        }
                    }
                }
            }
        }
        @for (name, svgs) in &rows {
            section id=(anchor(name)) {
                h2 { (name) }
                div.grid { @for svg in svgs { (figure(svg)) } }
            }
        }
        footer {
            "Written by furi " (env!("CARGO_PKG_VERSION")) ". A hollow vermillion mark on the axis: the furi was absent from that take. "
            "Shaded on the tempo chart: the range the tempo curve ran through inside the furi."
        }
    };
    Ok(document(&format!("{who} · {story} · furi"), body))
}

fn anchor(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| if c.is_alphanumeric() { c } else { '-' })
        .collect();
    format!("furi-{safe}")
}
