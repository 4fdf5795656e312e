//! The page of one session: the timeline of the take, the furi table, per furi the
//! tempo curve, the angle traces (most different first) and the stick figures, then
//! the warnings, data quality, options in effect, furi version and method.

use super::{document, figure, fixed, grade_class, signed, utc};
use crate::figures::{FigureError, stick, tempo, timeline, traces};
use crate::grade::Grade;
use crate::read::prepare::Options;
use crate::report::{FuriResult, Report};
use crate::skeleton::SessionFigures;
use maud::{Markup, html};

/// How many angle figures of a furi are shown open; the others are folded under them.
pub const OPEN_ANGLES: usize = 9;

/// What a session page is made of.
#[derive(Clone, Copy, Debug)]
pub struct PageInput<'a> {
    pub report: &'a Report,
    /// The options the session was analysed with.
    pub options: &'a Options,
    /// The poses for the stick figures, or why there are none.
    pub figures: Result<&'a SessionFigures, &'a str>,
    /// A link to the student's page, relative to this page.
    pub student_page: Option<&'a str>,
}

/// The session's file name, for titles.
fn session_name(report: &Report) -> String {
    std::path::Path::new(&report.session.file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| report.session.file.clone())
}

pub fn session_page(input: &PageInput) -> Result<String, FigureError> {
    let report = input.report;
    let name = session_name(report);
    let title = format!("{name} · {} · furi", report.story.name);
    let mut furi_sections = Vec::with_capacity(report.furi.len());
    for (i, f) in report.furi.iter().enumerate() {
        furi_sections.push(furi_section(input, i, f)?);
    }
    let timeline = timeline::draw(report)?.svg;
    let body = html! {
        header {
            h1 { (name) }
            p.sub {
                "story " strong { (report.story.name) }
                " · " (fixed(report.session.duration_s, 1)) " s at " (fixed(report.session.rate_hz, 0)) " Hz"
                @if let Some(when) = report.session.modified_unix_ms.and_then(utc) { " · recorded " (when) }
                @if let Some(href) = input.student_page { " · " a href=(href) { "all takes of this student" } }
            }
            div.headline {
                span.score.badge.(grade_class(Grade::of_score(report.summary.score))) {
                    (fixed(report.summary.score, 1))
                }
                span {
                    (report.summary.furi_found) " of " (report.summary.furi_expected) " furi found · total duration "
                    (signed(report.summary.total_duration_diff_s, 2)) " s against the teacher · mean |Δ| "
                    (fixed(report.summary.mean_abs_duration_diff_s, 2)) " s"
                }
            }
            nav {
                a href="#timeline" { "Timeline" }
                a href="#furi" { "Furi" }
                @for (i, f) in report.furi.iter().enumerate() { a href=(format!("#furi-{}", i + 1)) { (i + 1) ". " (f.name) } }
                a href="#warnings" { "Warnings" }
                a href="#quality" { "Data quality" }
                a href="#options" { "Options" }
                a href="#method" { "Method" }
            }
        }
        section #timeline {
            h2 { "Timeline" }
            (figure(&timeline))
            p.note { "Each furi found, as a span of the take; below it, the teacher's duration of that furi from the same start. Grey: the take between furi, with the length of each gap." }
            @let absent: Vec<&str> = report.furi.iter().filter(|f| !f.present).map(|f| f.name.as_str()).collect();
            @if absent.is_empty() { p { "Every furi of the story was found." } }
            @else { p { strong { "Absent: " } (absent.join(", ")) } }
        }
        section #furi {
            h2 { "Furi" }
            (furi_table(report))
        }
        @for s in &furi_sections { (s) }
        section #warnings {
            h2 { "Warnings" }
            @if report.warnings.is_empty() { p { "None." } }
            @else { ul.warnings { @for w in &report.warnings { li { (w) } } } }
        }
        section #quality { h2 { "Data quality" } (quality(report)) }
        section #options { h2 { "Options in effect" } (options(input.options, report)) }
        section #method { h2 { "Method and version" } (method(report)) }
        footer {
            "Written by furi " (env!("CARGO_PKG_VERSION")) " from report schema " (report.schema)
            " (furi " (report.furi_version) "). Figures: student solid blue, teacher dashed vermillion."
        }
    };
    Ok(document(&title, body))
}

/// The page of a session whose figures could not be drawn: its furi table and why,
/// so that the report's other files are still written and the page says what
/// happened.
pub fn failed_page(report: &Report, reason: &str) -> String {
    let name = session_name(report);
    let body = html! {
        h1 { (name) }
        p.sub { "story " strong { (report.story.name) } }
        p { strong { "The figures of this page could not be drawn: " } (reason) }
        section #furi { h2 { "Furi" } (furi_table(report)) }
    };
    document(&format!("{name} · {} · furi", report.story.name), body)
}

/// The furi table, as the TUI shows it.
pub fn furi_table(report: &Report) -> Markup {
    html! {
        table {
            thead { tr {
                th { "#" } th.l { "furi" } th { "start s" } th { "end s" } th { "dur s" } th { "teacher s" }
                th { "Δ s" } th { "Δ %" } th { "cost" } th { "present" } th { "score" }
            } }
            tbody {
                @for (i, f) in report.furi.iter().enumerate() {
                    tr {
                        td { (i + 1) }
                        td.l { a href=(format!("#furi-{}", i + 1)) { (f.name) } }
                        @if f.present {
                            td { (fixed(f.start_s, 2)) } td { (fixed(f.end_s, 2)) } td { (fixed(f.duration_s, 2)) }
                            td { (fixed(f.teacher_duration_s, 2)) }
                            @let g = grade_class(Grade::of_duration_pct(f.duration_diff_pct));
                            td.(g) { (signed(f.duration_diff_s, 2)) }
                            td.(g) { (signed(f.duration_diff_pct, 1)) " %" }
                            td { (cost(f.cost)) }
                            td { "✓ " (fixed(f.confidence, 2)) }
                            td.(grade_class(Grade::of_score(f.score))) { (fixed(f.score, 1)) }
                        } @else {
                            td.absent.l colspan="3" { "absent" }
                            td { (fixed(f.teacher_duration_s, 2)) }
                            td {} td {}
                            td { (cost(f.cost)) }
                            td.absent { "✗ " (fixed(f.confidence, 2)) }
                            td { (fixed(f.score, 1)) }
                        }
                    }
                }
            }
        }
        p.note { "Δ: student minus teacher. Tints: duration within 5 % / 15 % / beyond, score 80+ / 60+ / below. Present: ✓ with the confidence that the furi is there, ✗ with the confidence that it is absent." }
    }
}

/// A matching cost; "-" for the sentinel of a furi with no candidate at all.
fn cost(c: f64) -> String {
    if c.is_finite() && c < 1e6 {
        fixed(c, 3)
    } else {
        "-".into()
    }
}

fn furi_section(input: &PageInput, index: usize, f: &FuriResult) -> Result<Markup, FigureError> {
    let report = input.report;
    let id = format!("furi-{}", index + 1);
    if !f.present {
        return Ok(html! {
            section.furi id=(id) {
                h2 { (index + 1) ". " (f.name) }
                p { strong { "Absent" } " (confidence " (fixed(f.confidence, 2)) "); the teacher's furi lasts "
                    (fixed(f.teacher_duration_s, 2)) " s." }
            }
        });
    }
    let rate = report.session.rate_hz;
    let tempo = tempo::draw(f)?;
    let angles = traces::angle_figures(f, rate);
    let mut drawn = Vec::with_capacity(angles.len());
    for a in &angles {
        drawn.push(a.chart.draw()?.svg);
    }
    let (open, folded) = drawn.split_at(drawn.len().min(OPEN_ANGLES));
    let poses = match input.figures {
        Ok(figures) => match figures.furi.get(index).and_then(|p| p.as_ref()) {
            Some(p) => match stick::draw(f, p, rate)? {
                Some(svg) => Ok(svg),
                None => Err("no poses for this furi".to_string()),
            },
            None => Err("no poses for this furi".to_string()),
        },
        Err(reason) => Err(reason.to_string()),
    };
    Ok(html! {
        section.furi id=(id) {
            h2 {
                (index + 1) ". " (f.name) " "
                span.badge.(grade_class(Grade::of_score(f.score))) { (fixed(f.score, 1)) }
            }
            p {
                "Found at " (fixed(f.start_s, 2)) "–" (fixed(f.end_s, 2)) " s: "
                (fixed(f.duration_s, 2)) " s against the teacher's " (fixed(f.teacher_duration_s, 2)) " s ("
                (signed(f.duration_diff_s, 2)) " s, " (signed(f.duration_diff_pct, 1)) " %); confidence "
                (fixed(f.confidence, 2)) ", cost " (cost(f.cost)) "."
            }
            div.grid {
                @if let Some(t) = &tempo { (figure(&t.svg)) }
                @else { p.note { "No tempo curve in the report." } }
                @if !f.chains.is_empty() {
                    table {
                        thead { tr { th.l { "chain" } th { "RMS Δ°" } } }
                        tbody { @for c in &f.chains { tr { td.l { (c.name) } td { (fixed(c.rms_diff_deg, 1)) } } } }
                    }
                }
            }
            h3 { "Angles, the most different first" }
            p.note { "Student and teacher at the aligned points of the warping path, on the student's time from the start of the furi; the title gives the mean |Δ| along the path." }
            @if drawn.is_empty() { p.note { "No angle traces in the report." } }
            div.grid { @for svg in open { (figure(svg)) } }
            @if !folded.is_empty() {
                details {
                    summary { (folded.len()) " more angles" }
                    div.grid { @for svg in folded { (figure(svg)) } }
                }
            }
            h3 { "Poses" }
            @match &poses {
                Ok(svg) => { (figure(svg)) p.note { "Front view: the dancer's left on the right. Side view: seen from the dancer's right, the front on the right. Both in the body frame, pelvises together." } }
                Err(reason) => { p.note { "No stick figures: " (reason) "." } }
            }
        }
    })
}

fn quality(report: &Report) -> Markup {
    let s = &report.session;
    let filled: usize = s.gaps.iter().map(|g| g.filled).sum();
    let unfilled: usize = s.gaps.iter().map(|g| g.unfilled_frames).sum();
    html! {
        dl.kv {
            dt { "file" } dd { (s.file) }
            dt { "format" } dd { (s.format) }
            dt { "frames" } dd { (s.frames) " at " (fixed(s.rate_hz, 2)) " Hz (" (fixed(s.duration_s, 2)) " s)" }
            dt { "file size" } dd { (s.file_size) " bytes" }
            dt { "marker set" } dd { (s.marker_set) }
            dt { "vertical axis" } dd { (s.up) }
        }
        @if s.gaps.is_empty() { p { "No gaps in the markers." } }
        @else {
            p { (s.gaps.len()) " markers had gaps: " (filled) " samples filled, " (unfilled) " frames left missing." }
            table {
                thead { tr { th.l { "marker" } th { "filled" } th { "missing frames" } th.l { "filled by" } } }
                tbody { @for g in &s.gaps { tr { td.l { (g.marker) } td { (g.filled) } td { (g.unfilled_frames) } td.l { (g.method) } } } }
            }
        }
    }
}

fn options(o: &Options, report: &Report) -> Markup {
    html! {
        dl.kv {
            dt { "marker set" } dd { @match &o.markers { Some(m) => { (m.name) }, None => { "chosen from the labels: " (report.session.marker_set) } } }
            dt { "vertical axis" } dd { @match o.up { Some(u) => { (u.name()) }, None => { "y for furi CSV, else detected: " (report.session.up) } } }
            dt { "standing pose" } dd { (fixed(o.standing.0, 2)) " s" }
            dt { "longest gap filled" } dd { (fixed(o.max_gap.0, 2)) " s" }
            dt { "low-pass" } dd { @match o.lowpass_hz { Some(hz) => { (fixed(hz, 1)) " Hz" }, None => { "off" } } }
            dt { "criterion" } dd { (o.criterion.name()) }
        }
    }
}

fn method(report: &Report) -> Markup {
    let m = &report.method;
    html! {
        dl.kv {
            dt { "furi" } dd { (report.furi_version) " (report schema " (report.schema) ")" }
            dt { "criterion" } dd { (m.criterion) }
            dt { "features" } dd { (m.features) }
            dt { "step pattern" } dd { (m.step_pattern) }
            dt { "story" } dd { (report.story.name) " (" (report.story.dir) ")" }
        }
        table {
            thead { tr { th.l { "teacher furi" } th.l { "file" } th { "start s" } th { "end s" } th { "dur s" } th.l { "span from" } } }
            tbody {
                @for r in &report.story.references {
                    tr { td.l { (r.name) } td.l { (r.file) } td { (fixed(r.start_s, 2)) } td { (fixed(r.end_s, 2)) }
                         td { (fixed(r.duration_s, 2)) } td.l { (r.trimmed_by) } }
                }
            }
        }
    }
}

/// The figures of a report as named SVG files' contents (what `furi plot` writes):
/// the timeline, then per furi its tempo curve, its angles and its poses.
pub fn figure_files(
    report: &Report,
    figures: Option<&SessionFigures>,
) -> Result<Vec<(String, String)>, FigureError> {
    let mut out = vec![("timeline.svg".to_string(), timeline::draw(report)?.svg)];
    let rate = report.session.rate_hz;
    for (i, f) in report.furi.iter().enumerate().filter(|(_, f)| f.present) {
        let prefix = format!("{:02}_{}", i + 1, file_safe(&f.name));
        if let Some(t) = tempo::draw(f)? {
            out.push((format!("{prefix}_tempo.svg"), t.svg));
        }
        for (rank, a) in traces::angle_figures(f, rate).iter().enumerate() {
            out.push((
                format!("{prefix}_angle{:02}_{}.svg", rank + 1, file_safe(&a.name)),
                a.chart.draw()?.svg,
            ));
        }
        if let Some(p) = figures.and_then(|s| s.furi.get(i)).and_then(|p| p.as_ref())
            && let Some(svg) = stick::draw(f, p, rate)?
        {
            out.push((format!("{prefix}_poses.svg"), svg));
        }
    }
    Ok(out)
}

/// A name as a file name: letters, digits, `-` and `_` kept, anything else `_`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> Report {
        serde_json::from_value(serde_json::json!({
            "schema": 1, "furi_version": "t",
            "session": {"file": "sessions/a/s1_take1.csv", "format": "native-csv", "file_size": 1,
                "modified_unix_ms": null, "rate_hz": 60.0, "frames": 600, "duration_s": 10.0,
                "marker_set": "paper32", "up": "+y", "gaps": []},
            "story": {"name": "a", "dir": "teacher/a", "references": [
                {"name": "01_<b>", "file": "01.csv", "start_s": 1.0, "end_s": 2.0, "duration_s": 1.0, "trimmed_by": "motion"}]},
            "method": {"criterion": "features", "features": "f", "step_pattern": "p"},
            "furi": [{"name": "01_<b>", "present": false, "confidence": 0.9, "start_s": 0.0, "end_s": 0.0,
                "duration_s": 0.0, "teacher_duration_s": 1.0, "duration_diff_s": 0.0, "duration_diff_pct": 0.0,
                "cost": 3.4e38, "start_frame": 0, "end_frame": 0, "score": 0.0, "angles": [], "chains": [],
                "tempo_pct": [], "traces": [], "aligned_frames": []}],
            "summary": {"furi_found": 0, "furi_expected": 1, "score": 0.0, "total_duration_diff_s": 0.0,
                "mean_abs_duration_diff_s": 0.0},
            "warnings": ["waist triangle missing at 5.000-6.000 s"]
        }))
        .unwrap()
    }

    #[test]
    fn a_page_escapes_what_the_files_name_and_lists_an_absent_furi() {
        let r = report();
        let html = session_page(&PageInput {
            report: &r,
            options: &Options::default(),
            figures: Err("no poses"),
            student_page: None,
        })
        .unwrap();
        assert!(
            html.contains("01_&lt;b&gt;") && !html.contains("01_<b>"),
            "not escaped"
        );
        assert!(html.contains("<strong>Absent: </strong>01_&lt;b&gt;"));
        assert!(html.contains("waist triangle missing at 5.000-6.000 s"));
        // The sentinel cost of a furi without any candidate is not printed.
        assert!(!html.contains("340282"), "the sentinel cost");
    }

    #[test]
    fn a_page_whose_figures_failed_still_has_the_furi_table_and_says_why() {
        let html = failed_page(&report(), "figure not drawn: x");
        assert!(html.contains("figure not drawn: x"));
        assert!(html.contains("<h2>Furi</h2>") && html.contains("absent"));
    }
}
