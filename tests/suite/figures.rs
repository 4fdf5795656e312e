//! The report's figures as pixels: every SVG of a sample page parses and renders
//! (resvg), and figures of known data have their lines, bands, spans and bones where
//! the values put them.
//!
//! The renderings are also written as PNG under the target folder
//! (`target/tmp/figures/`), to be looked at.

use furi::analysis::{Options, analyze_prepared, prepare};
use furi::body_frame::BodyPos;
use furi::figures::chart::{Chart, Layer, Series};
use furi::figures::scale::Span;
use furi::figures::{self, BLUE, STUDENT, TEACHER, VERMILLION};
use furi::marker_set::Role;
use furi::page::session::figure_files;
use furi::page::{PageInput, session_page};
use furi::report::Report;
use furi::skeleton::{FuriFigure, Pose, SessionFigures, story_figures};
use furi::story::load_story;
use glam::Vec3;
use plotters::style::RGBColor;
use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg;
use std::path::PathBuf;
use std::sync::OnceLock;

fn fonts() -> &'static usvg::FontdbResolver {
    static FONTS: OnceLock<usvg::FontdbResolver> = OnceLock::new();
    // The figures name the generic sans-serif family; fontdb maps it to Arial by
    // default, which a Linux machine seldom has.
    FONTS.get_or_init(|| {
        usvg::FontdbResolver::new(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_system_fonts();
            let sans = ["DejaVu Sans", "Liberation Sans", "Noto Sans"]
                .into_iter()
                .find(|name| {
                    db.faces()
                        .any(|f| f.families.iter().any(|(n, _)| n == name))
                });
            if let Some(name) = sans {
                db.set_sans_serif_family(name);
            }
            db
        })
    })
}

/// Parses and renders an SVG at its own size; panics with the parser's message.
fn render(svg: &str, what: &str) -> Pixmap {
    let resolvers = usvg::Resolvers {
        font: fonts(),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers)
        .unwrap_or_else(|e| panic!("{what}: the SVG does not parse: {e}"));
    let size = tree.size().to_int_size();
    let mut pixmap = Pixmap::new(size.width(), size.height()).expect("a non-empty figure");
    resvg::render(&tree, Transform::default(), &mut pixmap.as_mut());
    pixmap
}

fn keep(pixmap: &Pixmap, name: &str) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("figures");
    std::fs::create_dir_all(&dir).unwrap();
    pixmap.save_png(dir.join(format!("{name}.png"))).unwrap();
}

fn rgb(pixmap: &Pixmap, x: f64, y: f64) -> (u8, u8, u8) {
    let p = pixmap
        .pixel(x.floor() as u32, y.floor() as u32)
        .unwrap_or_else(|| panic!("({x}, {y}) is outside the figure"))
        .demultiply();
    (p.red(), p.green(), p.blue())
}

fn is(c: (u8, u8, u8), want: RGBColor, tolerance: i32) -> bool {
    let d = |a: u8, b: u8| (i32::from(a) - i32::from(b)).abs();
    d(c.0, want.0) <= tolerance && d(c.1, want.1) <= tolerance && d(c.2, want.2) <= tolerance
}

const WHITE: RGBColor = RGBColor(255, 255, 255);

/// White, black or a grey between: no colour of any series.
fn grey(c: (u8, u8, u8)) -> bool {
    let (lo, hi) = (c.0.min(c.1).min(c.2), c.0.max(c.1).max(c.2));
    hi - lo <= 6
}

/// The rows of column `x` (between `from` and `to`) whose pixel is `colour`.
fn rows_of(pixmap: &Pixmap, x: f64, from: f64, to: f64, colour: RGBColor) -> Vec<f64> {
    (from.max(0.0) as u32..to.min(f64::from(pixmap.height())) as u32)
        .map(f64::from)
        .filter(|y| is(rgb(pixmap, x, *y), colour, 40))
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The first session of the samples with its report and poses.
fn sample() -> (Report, SessionFigures, Options) {
    let (session, teacher) = crate::util::first_session();
    let options = Options::default();
    let story = load_story(&teacher, &options).unwrap();
    let prepared = prepare(&session, &options).unwrap();
    let report = analyze_prepared(&prepared, &story, &options, &mut |_| true).unwrap();
    let figures = story_figures(&report, &prepared, &story);
    (report, figures, options)
}

/// The inline SVGs of an HTML page.
fn inline_svgs(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find("<svg") {
        let end = rest[start..].find("</svg>").expect("every <svg> is closed") + start + 6;
        out.push(&rest[start..end]);
        rest = &rest[end..];
    }
    out
}

#[test]
fn every_figure_of_a_sample_session_parses_and_renders() {
    let (report, figures, options) = sample();
    let files = figure_files(&report, Some(&figures)).unwrap();
    let present = report.furi.iter().filter(|f| f.present).count();
    assert!(present >= 2, "{present} furi found in the sample");
    // The timeline; per furi found its tempo curve, every angle and the poses.
    let angles: usize = report
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| f.traces.len())
        .sum();
    assert_eq!(files.len(), 1 + present * 2 + angles);
    for (name, svg) in &files {
        let pixmap = render(svg, name);
        // Something is drawn on the white: at least a hundredth of the pixels.
        let inked = pixmap
            .pixels()
            .iter()
            .filter(|p| p.red() < 200 || p.blue() < 200)
            .count();
        assert!(inked * 100 > pixmap.pixels().len(), "{name}: nearly blank");
        if !name.contains("_angle") || name.contains("_angle01") {
            keep(&pixmap, name.trim_end_matches(".svg"));
        }
    }
    // The page holds the same figures inline, every one of which renders too.
    let html = session_page(&PageInput {
        report: &report,
        options: &options,
        figures: Ok(&figures),
        student_page: None,
    })
    .unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("figures");
    std::fs::write(dir.join("page.html"), &html).unwrap();
    let inline = inline_svgs(&html);
    assert_eq!(inline.len(), files.len());
    for (i, svg) in inline.iter().enumerate() {
        render(svg, &format!("inline figure {i}"));
    }
}

/// A chart of two known traces on a fixed range.
fn known_traces() -> (Chart, Vec<f64>) {
    let x: Vec<f64> = (0..=100).map(|i| f64::from(i) * 0.02).collect();
    // The student climbs from 95 to 115 degrees; the teacher holds 100.
    let student: Vec<Option<f64>> = x.iter().map(|t| Some(95.0 + 10.0 * t)).collect();
    let teacher: Vec<Option<f64>> = x.iter().map(|_| Some(100.0)).collect();
    let mut chart = Chart::new("known", (400, 220), Span::new(0.0, 2.0))
        .layer(Layer::Line {
            series: Series::new(x.clone(), teacher),
            stroke: TEACHER,
        })
        .layer(Layer::Line {
            series: Series::new(x.clone(), student),
            stroke: STUDENT,
        });
    chart.y = Some(Span::new(90.0, 120.0));
    (chart, x)
}

#[test]
fn a_known_trace_has_its_line_where_its_values_are() {
    let (chart, _) = known_traces();
    let drawn = chart.draw().unwrap();
    let pixmap = render(&drawn.svg, "known traces");
    keep(&pixmap, "known_traces");
    let plot = drawn.plot;
    let (_, top) = plot.pixel(0.0, 120.0);
    let (_, bottom) = plot.pixel(0.0, 90.0);
    for t in [0.25, 0.8, 1.3, 1.75] {
        let (px, py) = plot.pixel(t, 95.0 + 10.0 * t);
        let rows = rows_of(&pixmap, px, top, bottom, BLUE);
        assert!(!rows.is_empty(), "no student line at t = {t}");
        assert!(
            (mean(&rows) + 0.5 - py).abs() <= 1.5,
            "student at t = {t}: rows {rows:?}, expected about {py}"
        );
        // Well above and below the line, the chart is white (grid lines aside).
        for dy in [-25.0, 25.0] {
            let c = rgb(&pixmap, px, py + dy);
            assert!(
                !is(c, BLUE, 60),
                "student colour {dy} px off the line at t = {t}"
            );
        }
    }
    // The teacher's line at 100 degrees: dashed, so its row has both its colour and
    // gaps along it.
    let (_, py) = plot.pixel(0.0, 100.0);
    let (x0, _) = plot.pixel(0.05, 100.0);
    let (x1, _) = plot.pixel(0.6, 100.0);
    let along: Vec<bool> = (x0 as u32..x1 as u32)
        .map(|x| {
            [py - 1.0, py, py + 0.5]
                .iter()
                .any(|y| is(rgb(&pixmap, f64::from(x), *y), VERMILLION, 40))
        })
        .collect();
    let on = along.iter().filter(|b| **b).count();
    assert!(
        on > along.len() / 3 && on < along.len() * 9 / 10,
        "teacher dashes: {on} of {} pixels",
        along.len()
    );
    // The student's solid line is unbroken along its length.
    for i in 5..95 {
        let t = f64::from(i) * 0.02;
        let (px, py) = plot.pixel(t, 95.0 + 10.0 * t);
        assert!(
            !rows_of(&pixmap, px, py - 3.0, py + 3.0, BLUE).is_empty(),
            "the student's line is broken at t = {t}"
        );
    }
}

#[test]
fn a_gap_in_a_trace_breaks_its_line() {
    let x: Vec<f64> = (0..=20).map(f64::from).collect();
    let y: Vec<Option<f64>> = (0..=20)
        .map(|i| (!(8..=12).contains(&i)).then_some(50.0))
        .collect();
    let mut chart = Chart::new("", (300, 150), Span::new(0.0, 20.0)).layer(Layer::Line {
        series: Series::new(x, y),
        stroke: STUDENT,
    });
    chart.y = Some(Span::new(0.0, 100.0));
    let drawn = chart.draw().unwrap();
    let pixmap = render(&drawn.svg, "gap");
    let (px, py) = drawn.plot.pixel(4.0, 50.0);
    assert!(!rows_of(&pixmap, px, py - 3.0, py + 3.0, BLUE).is_empty());
    let (px, py) = drawn.plot.pixel(10.0, 50.0);
    assert!(
        rows_of(&pixmap, px, py - 3.0, py + 3.0, BLUE).is_empty(),
        "drawn across the gap"
    );
}

#[test]
fn a_band_and_spans_shade_where_they_are() {
    let x: Vec<f64> = (0..=10).map(f64::from).collect();
    let mut chart = Chart::new("", (300, 200), Span::new(0.0, 10.0))
        .layer(Layer::Spans {
            spans: vec![(1.0, 2.0)],
            colour: figures::GREEN,
            opacity: 0.5,
        })
        .layer(Layer::Band {
            x: x.clone(),
            lower: x.iter().map(|_| Some(40.0)).collect(),
            upper: x.iter().map(|_| Some(60.0)).collect(),
            colour: VERMILLION,
            opacity: 1.0,
        });
    chart.y = Some(Span::new(0.0, 100.0));
    let drawn = chart.draw().unwrap();
    let pixmap = render(&drawn.svg, "band");
    keep(&pixmap, "band_and_spans");
    let p = drawn.plot;
    let at = |x: f64, y: f64| {
        let (px, py) = p.pixel(x, y);
        rgb(&pixmap, px, py)
    };
    assert!(
        is(at(5.0, 50.0), VERMILLION, 10),
        "inside the band: {:?}",
        at(5.0, 50.0)
    );
    assert!(
        is(at(5.0, 75.0), WHITE, 10),
        "above the band: {:?}",
        at(5.0, 75.0)
    );
    assert!(
        is(at(5.0, 25.0), WHITE, 10),
        "below the band: {:?}",
        at(5.0, 25.0)
    );
    // The span, half-transparent green, from its start to its end only.
    let green = at(1.5, 85.0);
    assert!(
        green.1 > green.0 && green.1 > 150 && green.0 < 200,
        "{green:?}"
    );
    assert!(is(at(3.5, 85.0), WHITE, 10));
}

/// A pose standing straight: pelvis at the origin, chest and head above it.
fn upright(lean_mm: f32) -> Pose {
    let mut pose = [BodyPos::MISSING; Role::COUNT];
    let mut put = |r: Role, x: f32, y: f32, z: f32| pose[r.index()] = BodyPos(Vec3::new(x, y, z));
    put(Role::WaistBack, 0.0, 0.0, -80.0);
    put(Role::WaistLeft, 120.0, 0.0, 40.0);
    put(Role::WaistRight, -120.0, 0.0, 40.0);
    put(Role::Chest, 0.0, 500.0, lean_mm);
    put(Role::HeadLeft, 60.0, 700.0, lean_mm);
    put(Role::HeadRight, -60.0, 700.0, lean_mm);
    put(Role::HeadTop, 0.0, 760.0, lean_mm);
    put(Role::RKnee, -120.0, -450.0, 40.0);
    put(Role::RFoot, -120.0, -900.0, 40.0);
    put(Role::LKnee, 120.0, -450.0, 40.0);
    put(Role::LFoot, 120.0, -900.0, 40.0);
    pose
}

#[test]
fn a_stick_figure_stands_where_its_pose_is() {
    let (report, ..) = sample();
    let furi = report.furi.iter().find(|f| f.present).unwrap();
    let n = furi.aligned_frames.len();
    let figure = FuriFigure {
        student: vec![upright(0.0); n],
        teacher: vec![upright(150.0); n],
    };
    let svg = furi::figures::stick::draw(furi, &figure, report.session.rate_hz)
        .unwrap()
        .unwrap();
    let pixmap = render(&svg, "stick figure");
    keep(&pixmap, "stick_known");
    // Five cells across, front row then side row, below a 24-pixel header. In the
    // front view the spine (x = 0) is the middle of the extent (-120..120 mm), so it
    // is the middle of the cell; the student's spine is drawn there, in blue.
    let cell_w = f64::from(pixmap.width()) / 5.0;
    let cell_h = (f64::from(pixmap.height()) - 24.0) / 2.0;
    for col in 0..5 {
        let x = cell_w * (f64::from(col) + 0.5);
        let y = 24.0 + 22.0 + (cell_h - 26.0) * 0.42;
        let hits: Vec<f64> = (x as u32 - 3..x as u32 + 4)
            .map(f64::from)
            .filter(|xx| is(rgb(&pixmap, *xx, y), BLUE, 50))
            .collect();
        assert!(
            !hits.is_empty(),
            "no spine in front cell {col} at ({x}, {y})"
        );
    }
    // In the side view the teacher leans 150 mm forward at the chest, the student
    // not at all: at chest height the teacher's bone is right of the student's.
    let row = 24.0 + cell_h;
    let (mut blue, mut red) = (Vec::new(), Vec::new());
    for yy in (row + 40.0) as u32..(row + 110.0) as u32 {
        for xx in 0..cell_w as u32 {
            let c = rgb(&pixmap, f64::from(xx), f64::from(yy));
            if is(c, BLUE, 50) {
                blue.push(f64::from(xx));
            }
            if is(c, VERMILLION, 50) {
                red.push(f64::from(xx));
            }
        }
    }
    assert!(
        !blue.is_empty() && !red.is_empty(),
        "side view: {} blue, {} vermillion",
        blue.len(),
        red.len()
    );
    assert!(
        mean(&red) > mean(&blue) + 3.0,
        "teacher {} student {}",
        mean(&red),
        mean(&blue)
    );
}

#[test]
fn the_timeline_puts_each_furi_at_its_seconds() {
    let (report, ..) = sample();
    let drawn = furi::figures::timeline::draw(&report).unwrap();
    let pixmap = render(&drawn.svg, "timeline");
    keep(&pixmap, "timeline_known");
    let x_of = |t: f64| drawn.plot.pixel(t, 0.0).0;
    let y_of = |v: f64| drawn.plot.pixel(0.0, v).1;
    // Inside each furi's span, above its label, the span's tint (its colour at 35 %
    // on white); just before its start, none of it.
    let tint = |c: RGBColor| {
        let mix = |v: u8| (0.35 * f64::from(v) + 0.65 * 255.0).round() as u8;
        RGBColor(mix(c.0), mix(c.1), mix(c.2))
    };
    for (i, f) in report.furi.iter().enumerate().filter(|(_, f)| f.present) {
        let colour = furi::figures::timeline::furi_colour(&report, i);
        let inside = rgb(&pixmap, x_of((f.start_s + f.end_s) / 2.0), y_of(1.8));
        assert!(
            is(inside, tint(colour), 8),
            "{}: {inside:?} inside its span",
            f.name
        );
        let before = rgb(&pixmap, x_of(f.start_s) - 4.0, y_of(1.8));
        assert!(
            !is(before, tint(colour), 8),
            "{}: its tint starts early",
            f.name
        );
        // The teacher's duration from the same start: a paler tint just inside its
        // end, and no colour just past it (white, or a grey grid line).
        let end = x_of(f.start_s + f.teacher_duration_s);
        let teacher = rgb(&pixmap, end - 3.0, y_of(0.4));
        assert!(
            !grey(teacher),
            "{}: no teacher's bar at its end: {teacher:?}",
            f.name
        );
        let past = rgb(&pixmap, end + 3.0, y_of(0.4));
        assert!(
            grey(past),
            "{}: the teacher's bar runs on: {past:?}",
            f.name
        );
    }
    // Between the take's start and the first furi (the standing pose): the take's
    // pale band, not a span.
    let first = report
        .furi
        .iter()
        .filter(|f| f.present)
        .map(|f| f.start_s)
        .fold(f64::INFINITY, f64::min);
    if first > 0.3 {
        let c = rgb(&pixmap, x_of(first / 2.0), y_of(1.4));
        assert!(is(c, RGBColor(0xEE, 0xEE, 0xEE), 6), "{c:?}");
    }
}
