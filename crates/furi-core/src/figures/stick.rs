//! A strip of stick figures at five points of a furi (its start, a quarter, half,
//! three quarters and its end along the student's time), front view above and side
//! view below, the student drawn over the teacher, both in the corrected body frame
//! so that their pelvises coincide. Every cell of a row has the same scale, which
//! holds every pose of the furi.

use super::scale::{aligned_seconds, equal_scale};
use super::{FigureError, GRID, INK, MUTED, STUDENT, Stroke, TEACHER, legend, svg, text};
use crate::report::FuriResult;
use crate::skeleton::{FuriFigure, Pose, View, segments};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

pub const POINTS: usize = 5;
const CELL: (u32, u32) = (170, 230);
const HEADER: u32 = 24;
/// Room around the figure, millimetres.
const PAD_MM: f64 = 100.0;

/// The trace points shown: evenly from the first to the last of `n`.
pub(crate) fn five_points(n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    (0..POINTS)
        .map(|k| ((k * (n - 1)) as f64 / (POINTS - 1) as f64).round() as usize)
        .collect()
}

fn draw_pose<DB: DrawingBackend, CT>(
    area: &DrawingArea<DB, CT>,
    pose: &Pose,
    view: View,
    stroke: Stroke,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    for (a, b) in segments(pose, view) {
        stroke.draw(area, vec![a, b])?;
    }
    Ok(())
}

/// The strip for one furi; None when there are no poses for it.
pub fn draw(
    furi: &FuriResult,
    figure: &FuriFigure,
    rate_hz: f64,
) -> Result<Option<String>, FigureError> {
    let n = figure.student.len();
    if n == 0 {
        return Ok(None);
    }
    let times = aligned_seconds(furi, rate_hz);
    let points = five_points(n);
    let size = (CELL.0 * POINTS as u32, HEADER + 2 * CELL.1);
    let svg = svg(size, |root| {
        root.draw(&Text::new(
            "Poses at five points of the furi",
            (6, 5),
            text(11.0, INK, HPos::Left, VPos::Top),
        ))?;
        legend(root, size.0 as i32 - 8, 12)?;
        let body = root.margin(HEADER, 0, 0, 0);
        let cells = body.split_evenly((2, POINTS));
        for (row, view) in View::BOTH.into_iter().enumerate() {
            let Some(extent) = figure.extent(view) else {
                continue;
            };
            // The drawing room of a cell: below its title line.
            let room = (f64::from(CELL.0 - 8), f64::from(CELL.1 - 26));
            let (xs, ys) = equal_scale(extent, PAD_MM, room);
            for (col, &i) in points.iter().enumerate() {
                let cell = &cells[row * POINTS + col];
                cell.draw(&Rectangle::new(
                    [(1, 1), (CELL.0 as i32 - 2, CELL.1 as i32 - 2)],
                    GRID.stroke_width(1),
                ))?;
                let when = times
                    .get(i)
                    .map_or(String::new(), |t| format!(" · {:.2} s", t.max(0.0) + 0.0));
                let title = format!("{} {}%{when}", view.name(), col * 100 / (POINTS - 1));
                cell.draw(&Text::new(
                    title,
                    (6, 5),
                    text(10.0, MUTED, HPos::Left, VPos::Top),
                ))?;
                let mut chart = ChartBuilder::on(cell)
                    .margin_top(22)
                    .margin_left(4)
                    .margin_right(4)
                    .margin_bottom(4)
                    .build_cartesian_2d(xs.range(), ys.range())?;
                chart
                    .configure_mesh()
                    .disable_mesh()
                    .disable_axes()
                    .draw()?;
                let area = chart.plotting_area();
                if let Some(teacher) = figure.teacher.get(i) {
                    draw_pose(area, teacher, view, TEACHER_BONE)?;
                }
                draw_pose(area, &figure.student[i], view, STUDENT_BONE)?;
            }
        }
        Ok(())
    })?;
    Ok(Some(svg))
}

/// Bones are drawn a little heavier than trace lines, with shorter dashes: a bone is
/// short, and a long dash would leave it undrawn.
const STUDENT_BONE: Stroke = Stroke {
    width: 3,
    ..STUDENT
};
const TEACHER_BONE: Stroke = Stroke {
    width: 2,
    dash: super::Dash::Dashed(5, 3),
    ..TEACHER
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_points_run_from_the_first_to_the_last() {
        assert_eq!(five_points(120), [0, 30, 60, 89, 119]);
        assert_eq!(five_points(3), [0, 1, 1, 2, 2]);
        assert_eq!(five_points(1), [0, 0, 0, 0, 0]);
        assert!(five_points(0).is_empty());
    }
}
