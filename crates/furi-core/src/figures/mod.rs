//! The report's figures as SVG, drawn with plotters' SVG backend: the timeline of a
//! take, the tempo curve and the angle traces of each furi, the stick-figure strip,
//! and the small multiples of a student's takes.
//!
//! Colours are the Okabe-Ito palette, which reads for the common colour-vision
//! deficiencies and in grey print; the student is a solid line and the teacher a
//! dashed one, so that the two are told apart without colour. Text sizes are
//! estimated (plotters without a font backend): the SVG names a generic family and
//! the browser picks the font.
//!
//! Every figure is pure: a report (and the poses, for the stick figures) in, an SVG
//! string out. It knows nothing of files, terminals or threads.

pub mod band;
pub mod chart;
pub mod scale;
pub mod stick;
pub mod takes;
pub mod tempo;
pub mod timeline;
pub mod traces;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Okabe-Ito: blue, the student.
pub const BLUE: RGBColor = RGBColor(0x00, 0x72, 0xB2);
/// Okabe-Ito: vermillion, the teacher.
pub const VERMILLION: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
pub const ORANGE: RGBColor = RGBColor(0xE6, 0x9F, 0x00);
pub const SKY: RGBColor = RGBColor(0x56, 0xB4, 0xE9);
pub const GREEN: RGBColor = RGBColor(0x00, 0x9E, 0x73);
pub const PURPLE: RGBColor = RGBColor(0xCC, 0x79, 0xA7);
/// Text and axes: near black, softer than black on screen and the same in print.
pub const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
/// Grid lines and rules.
pub const GRID: RGBColor = RGBColor(0xDD, 0xDD, 0xDD);
pub const MUTED: RGBColor = RGBColor(0x66, 0x66, 0x66);

/// Colours of successive furi on the timeline (Okabe-Ito without its yellow, which
/// does not read on white).
pub const FURI_COLOURS: [RGBColor; 6] = [BLUE, ORANGE, GREEN, PURPLE, SKY, VERMILLION];

/// The generic family every figure's text names.
pub const FONT: &str = "sans-serif";

/// Whether a line is drawn solid or dashed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    /// Dash and gap lengths in pixels.
    Dashed(u32, u32),
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    pub colour: RGBColor,
    pub width: u32,
    pub dash: Dash,
}

/// The student: solid blue.
pub const STUDENT: Stroke = Stroke {
    colour: BLUE,
    width: 2,
    dash: Dash::Solid,
};

/// The teacher: dashed vermillion.
pub const TEACHER: Stroke = Stroke {
    colour: VERMILLION,
    width: 2,
    dash: Dash::Dashed(8, 5),
};

impl Stroke {
    pub fn style(self) -> ShapeStyle {
        ShapeStyle {
            color: self.colour.to_rgba(),
            filled: false,
            stroke_width: self.width,
        }
    }

    /// Draws a polyline in this stroke on any drawing area.
    fn draw<DB, CT>(
        self,
        area: &DrawingArea<DB, CT>,
        points: Vec<CT::From>,
    ) -> Result<(), FigureError>
    where
        DB: DrawingBackend,
        DB::ErrorType: 'static,
        CT: plotters::coord::CoordTranslate,
        CT::From: Clone,
    {
        match self.dash {
            Dash::Solid => area.draw(&PathElement::new(points, self.style()))?,
            Dash::Dashed(on, off) => area.draw(&DashedPathElement::new(
                points,
                on as i32,
                off as i32,
                self.style(),
            ))?,
        }
        Ok(())
    }
}

/// A drawing that failed. The SVG backend writes to a string, so this is a bug in a
/// figure, never a property of the data; it is reported, not a panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FigureError(pub String);

impl std::fmt::Display for FigureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "figure not drawn: {}", self.0)
    }
}

impl std::error::Error for FigureError {}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        FigureError(e.to_string())
    }
}

/// A figure's text style, `px` pixels high (plotters' size is 1.24 times the SVG's
/// font-size, whole pixels keep it short), anchored by `h` and `v`.
pub fn text(px: f64, colour: RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, px * 1.24).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(h, v),
    }
}

/// Draws `draw` on a white SVG of `size` pixels and gives the SVG.
pub fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), FigureError>,
) -> Result<String, FigureError> {
    let mut out = String::with_capacity(16 * 1024);
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(out)
}

/// The student and teacher key drawn in a corner: a short solid and a short dashed
/// line with their names, right-aligned at `right`, on the line `y` (pixels).
pub fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    right: i32,
    y: i32,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let style = text(10.0, INK, HPos::Left, VPos::Center);
    let entries = [(STUDENT, "student"), (TEACHER, "teacher")];
    // Estimated text widths (about 0.6 em per character at 10 px).
    let widths: Vec<i32> = entries.iter().map(|(_, n)| n.len() as i32 * 6).collect();
    let total: i32 = widths.iter().map(|w| w + 28).sum();
    let mut x = right - total;
    for ((stroke, name), w) in entries.iter().zip(widths) {
        stroke.draw(root, vec![(x, y), (x + 20, y)])?;
        root.draw(&Text::new(*name, (x + 23, y), style.clone()))?;
        x += w + 28;
    }
    Ok(())
}

/// Shortens a label to about `max_px` pixels in text `px` high, with an ellipsis,
/// for text that must stay inside a span.
pub(crate) fn fit_label(label: &str, max_px: f64, px: f64) -> Option<String> {
    let per_char = px * 0.6;
    let room = (max_px / per_char).floor() as usize;
    let n = label.chars().count();
    if n <= room {
        Some(label.to_string())
    } else if room >= 4 {
        Some(label.chars().take(room - 1).chain(['…']).collect())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_shortened_to_their_room() {
        assert_eq!(
            fit_label("01_hiraki", 200.0, 10.0).as_deref(),
            Some("01_hiraki")
        );
        assert_eq!(
            fit_label("01_hiraki", 40.0, 10.0).as_deref(),
            Some("01_hi…")
        );
        assert_eq!(fit_label("01_hiraki", 10.0, 10.0), None);
    }

    #[test]
    fn an_empty_figure_is_a_white_svg_of_its_size() {
        let s = svg((120, 80), |_| Ok(())).unwrap();
        assert!(s.starts_with("<svg"), "{s}");
        assert!(s.contains("viewBox=\"0 0 120 80\""), "{s}");
    }
}
