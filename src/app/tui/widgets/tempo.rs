//! The tempo curve of the selected furi: the student's tempo relative to the
//! teacher's along the furi, percent (above zero: faster), with the cursor.

use crate::app::tui::state::App;
use crate::app::tui::ui::pane_block;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Line;
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph};

pub fn render(app: &App, frame: &mut Frame, area: Rect, focused: bool) {
    let block = pane_block(" Tempo ", focused);
    let Some(furi) = app.selected_furi() else {
        frame.render_widget(
            Paragraph::new(Line::styled(
                "No furi selected.",
                Style::new().fg(Color::DarkGray),
            ))
            .block(block),
            area,
        );
        return;
    };
    let values: Vec<f64> = furi
        .tempo_pct
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    if values.is_empty() {
        let text = if furi.present {
            "No tempo curve in the report."
        } else {
            "This furi is absent."
        };
        frame.render_widget(
            Paragraph::new(Line::styled(text, Style::new().fg(Color::DarkGray))).block(block),
            area,
        );
        return;
    }
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let time = app
        .cursor_time()
        .map(|t| format!("t {t:.2}s · "))
        .unwrap_or_default();
    let mean = super::signed(mean, 0);
    let block = block.title(Line::from(format!(" {time}mean {mean}% ")).right_aligned());
    let points: Vec<(f64, f64)> = values
        .iter()
        .enumerate()
        .map(|(i, v)| (i as f64, *v))
        .collect();
    let last = (values.len().saturating_sub(1)).max(1) as f64;
    let top = values.iter().fold(10.0f64, |m, v| m.max(v.abs()));
    let top = (top / 10.0).ceil() * 10.0;
    let zero = [(0.0, 0.0), (last, 0.0)];
    let trace_points = app.points().max(1);
    let x = app.point as f64 * last / (trace_points.saturating_sub(1)).max(1) as f64;
    let cursor = [(x, -top), (x, top)];
    // Each student hold as a bar along the foot of the chart, where the curve rarely is.
    let foot = -top * 0.9;
    let hold_bars: Vec<[(f64, f64); 2]> = crate::figures::tempo::student_holds(furi)
        .into_iter()
        .filter(|_| furi.duration_s > 0.0)
        .map(|(a, b)| {
            let at = |t: f64| (t / furi.duration_s * last).clamp(0.0, last);
            [(at(a), foot), (at(b), foot)]
        })
        .collect();
    let mut datasets = vec![
        Dataset::default()
            .data(&zero)
            .graph_type(GraphType::Line)
            .marker(Marker::Braille)
            .style(Style::new().fg(Color::DarkGray)),
        Dataset::default()
            .data(&cursor)
            .graph_type(GraphType::Line)
            .marker(Marker::Braille)
            .style(Style::new().fg(Color::White)),
        Dataset::default()
            .data(&points)
            .graph_type(GraphType::Line)
            .marker(Marker::Braille)
            .style(Style::new().fg(Color::Cyan)),
    ];
    datasets.extend(hold_bars.iter().map(|bar| {
        Dataset::default()
            .data(bar)
            .graph_type(GraphType::Line)
            .marker(Marker::Block)
            .style(Style::new().fg(Color::Yellow))
    }));
    let block = match ma_summary(furi, area.width.saturating_sub(4) as usize) {
        Some(text) => block.title_bottom(Line::from(text).right_aligned()),
        None => block,
    };
    let chart = Chart::new(datasets)
        .block(block)
        .x_axis(
            Axis::default()
                .bounds([0.0, last])
                .style(Style::new().fg(Color::DarkGray)),
        )
        .y_axis(
            Axis::default()
                .bounds([-top, top])
                .labels([
                    format!("-{top:.0}%"),
                    "0".to_string(),
                    format!("+{top:.0}%"),
                ])
                .style(Style::new().fg(Color::DarkGray)),
        );
    frame.render_widget(chart, area);
}

/// The tempo by thirds and the holds in a line of at most `width` characters:
/// `jo +3% ha -5% kyu +12% · ▄ 2 holds (1 skipped, 1 added)`, shortened to
/// `jo +3% ha -5% kyu +12% · ▄ 2/2` (the student's holds, the teacher's) and then to the thirds alone where it must be;
/// None for a report without them or a pane too narrow.
pub fn ma_summary(furi: &crate::report::FuriResult, width: usize) -> Option<String> {
    let ma = &furi.ma;
    let parts = ma.tempo_parts_pct.map(|p| {
        format!(
            "jo {}% ha {}% kyu {}%",
            super::signed(p.jo, 0),
            super::signed(p.ha, 0),
            super::signed(p.kyu, 0)
        )
    });
    let held = ma.holds.len() + ma.added_holds.len();
    let any = held + ma.skipped_holds.len() > 0;
    let changes: Vec<String> = [
        (ma.skipped_holds.len(), "skipped"),
        (ma.added_holds.len(), "added"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    let plural = if held == 1 { "" } else { "s" };
    let long = if changes.is_empty() {
        format!("▄ {held} hold{plural}")
    } else {
        format!("▄ {held} hold{plural} ({})", changes.join(", "))
    };
    // The student's holds against the teacher's.
    let short = format!("▄ {held}/{}", ma.holds.len() + ma.skipped_holds.len());
    let join = |holds: Option<&str>| {
        let text: Vec<&str> = parts.as_deref().into_iter().chain(holds).collect();
        (!text.is_empty()).then(|| format!(" {} ", text.join(" · ")))
    };
    let candidates = if any {
        vec![join(Some(&long)), join(Some(&short)), join(None)]
    } else {
        vec![join(None)]
    };
    candidates
        .into_iter()
        .flatten()
        .find(|t| t.chars().count() <= width)
}
