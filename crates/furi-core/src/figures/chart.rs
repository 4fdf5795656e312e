//! One chart of lines over an x axis, built of layers drawn in order: shaded
//! stretches (holds), shaded areas between two curves (a tolerance band), rules,
//! lines and points. The tempo curve, the angle traces and the takes' small
//! multiples are each one of these.

use super::scale::Span;
use super::{FigureError, GRID, INK, MUTED, Stroke, legend, svg, text};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

/// A line that may have gaps: `None` values break it.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub x: Vec<f64>,
    pub y: Vec<Option<f64>>,
}

impl Series {
    pub fn new(x: Vec<f64>, y: Vec<Option<f64>>) -> Series {
        Series { x, y }
    }

    /// The unbroken stretches, each as (x, y) points.
    pub fn runs(&self) -> Vec<Vec<(f64, f64)>> {
        let mut runs = Vec::new();
        let mut run = Vec::new();
        for (x, y) in self.x.iter().zip(&self.y) {
            match y.filter(|v| v.is_finite()) {
                Some(v) if x.is_finite() => run.push((*x, v)),
                _ => {
                    if !run.is_empty() {
                        runs.push(std::mem::take(&mut run));
                    }
                }
            }
        }
        if !run.is_empty() {
            runs.push(run);
        }
        runs
    }

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.y.iter().flatten().copied()
    }
}

/// What a chart is drawn of, back to front in the order given.
#[derive(Clone, Debug, PartialEq)]
pub enum Layer {
    /// Shaded stretches of the x axis over the whole height (holds, for instance).
    Spans {
        spans: Vec<(f64, f64)>,
        colour: RGBColor,
        opacity: f64,
    },
    /// The area between two curves at the same x (a tolerance band), broken where
    /// either is missing.
    Band {
        x: Vec<f64>,
        lower: Vec<Option<f64>>,
        upper: Vec<Option<f64>>,
        colour: RGBColor,
        opacity: f64,
    },
    /// A horizontal line across the chart (zero, for instance).
    Rule {
        y: f64,
        colour: RGBColor,
    },
    Line {
        series: Series,
        stroke: Stroke,
    },
    /// A mark at each point, filled or hollow (an absent furi, for instance).
    Points {
        series: Series,
        colour: RGBColor,
        filled: bool,
    },
}

impl Layer {
    /// The y values the chart's range must hold.
    fn values(&self) -> Vec<f64> {
        match self {
            Layer::Spans { .. } => Vec::new(),
            Layer::Band { lower, upper, .. } => {
                lower.iter().chain(upper).flatten().copied().collect()
            }
            Layer::Rule { y, .. } => vec![*y],
            Layer::Line { series, .. } | Layer::Points { series, .. } => series.values().collect(),
        }
    }
}

/// How the x axis is labelled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum XLabels {
    /// Numbers with so many decimals.
    Numbers(usize),
    /// The values 0, 1, ... name categories (takes); these are their names.
    Names,
}

/// A chart: title, axes, layers.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    pub title: String,
    pub size: (u32, u32),
    pub x: Span,
    /// None: from the layers' values.
    pub y: Option<Span>,
    /// The least height of the y range when it comes from the values.
    pub min_y_width: f64,
    pub x_desc: String,
    pub y_desc: String,
    pub x_labels: XLabels,
    /// Category names for [`XLabels::Names`].
    pub names: Vec<String>,
    pub layers: Vec<Layer>,
    /// Whether the student / teacher key is drawn.
    pub legend: bool,
}

/// Where the plotting area of a drawn chart lies, to find a value's pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotArea {
    /// Pixel of (x.lo, y.lo) and of (x.hi, y.hi).
    pub low: (i32, i32),
    pub high: (i32, i32),
    pub x: Span,
    pub y: Span,
}

impl PlotArea {
    /// The pixel (in the SVG's own units) of a value.
    pub fn pixel(&self, x: f64, y: f64) -> (f64, f64) {
        let px = f64::from(self.low.0) + self.x.fraction(x) * f64::from(self.high.0 - self.low.0);
        let py = f64::from(self.low.1) + self.y.fraction(y) * f64::from(self.high.1 - self.low.1);
        (px, py)
    }
}

/// A drawn chart.
#[derive(Clone, Debug)]
pub struct Drawn {
    pub svg: String,
    pub plot: PlotArea,
}

impl Chart {
    pub fn new(title: impl Into<String>, size: (u32, u32), x: Span) -> Chart {
        Chart {
            title: title.into(),
            size,
            x,
            y: None,
            min_y_width: 1.0,
            x_desc: String::new(),
            y_desc: String::new(),
            x_labels: XLabels::Numbers(1),
            names: Vec::new(),
            layers: Vec::new(),
            legend: false,
        }
    }

    pub fn layer(mut self, layer: Layer) -> Chart {
        self.layers.push(layer);
        self
    }

    /// The y range: as given, else the values' range, at least `min_y_width` tall,
    /// with a little room above and below.
    pub(crate) fn y_span(&self) -> Span {
        if let Some(y) = self.y {
            return y;
        }
        let values = self.layers.iter().flat_map(|l| l.values());
        Span::of(values)
            .unwrap_or(Span::new(0.0, self.min_y_width))
            .at_least(self.min_y_width)
            .padded(0.06)
    }

    pub fn draw(&self) -> Result<Drawn, FigureError> {
        let y = self.y_span();
        let x = self.x;
        let mut plot = None;
        let title_h = if self.title.is_empty() { 0 } else { 18 };
        let legend_h = if self.legend { 16 } else { 0 };
        let svg = svg(self.size, |root| {
            let mut chart = ChartBuilder::on(root)
                .margin_top(6 + title_h + legend_h)
                .margin_right(10)
                .margin_left(4)
                .margin_bottom(2)
                .x_label_area_size(if self.x_desc.is_empty() { 18 } else { 30 })
                .y_label_area_size(if self.y_desc.is_empty() { 34 } else { 46 })
                .build_cartesian_2d(x.range(), y.range())?;
            let names = &self.names;
            let name_of = |v: &f64| -> String {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            };
            let number = |v: &f64| match self.x_labels {
                XLabels::Numbers(d) => format!("{v:.d$}"),
                XLabels::Names => name_of(v),
            };
            let x_count = match self.x_labels {
                XLabels::Numbers(_) => 6,
                XLabels::Names => names.len().clamp(1, 12),
            };
            chart
                .configure_mesh()
                .x_labels(x_count)
                .y_labels(5)
                .x_label_formatter(&number)
                .y_label_formatter(&|v| format!("{v:.0}"))
                .label_style(text(10.0, INK, HPos::Center, VPos::Center))
                .axis_desc_style(text(10.0, MUTED, HPos::Center, VPos::Center))
                .x_desc(self.x_desc.as_str())
                .y_desc(self.y_desc.as_str())
                .axis_style(MUTED)
                .bold_line_style(GRID)
                .light_line_style(TRANSPARENT)
                .draw()?;
            let area = chart.plotting_area();
            for layer in &self.layers {
                draw_layer(area, layer, x, y)?;
            }
            plot = Some(PlotArea {
                low: chart.backend_coord(&(x.lo, y.lo)),
                high: chart.backend_coord(&(x.hi, y.hi)),
                x,
                y,
            });
            if !self.title.is_empty() {
                root.draw(&Text::new(
                    self.title.clone(),
                    (6, 5),
                    text(11.0, INK, HPos::Left, VPos::Top),
                ))?;
            }
            if self.legend {
                legend(root, self.size.0 as i32 - 8, 4 + title_h + 8)?;
            }
            Ok(())
        })?;
        let plot = plot.ok_or_else(|| FigureError("no plotting area".into()))?;
        Ok(Drawn { svg, plot })
    }
}

type Area<'a> = DrawingArea<
    SVGBackend<'a>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

fn draw_layer(area: &Area, layer: &Layer, x: Span, y: Span) -> Result<(), FigureError> {
    match layer {
        Layer::Spans {
            spans,
            colour,
            opacity,
        } => {
            for &(a, b) in spans {
                let (a, b) = (a.clamp(x.lo, x.hi), b.clamp(x.lo, x.hi));
                if b > a {
                    area.draw(&Rectangle::new(
                        [(a, y.lo), (b, y.hi)],
                        colour.mix(*opacity).filled(),
                    ))?;
                }
            }
        }
        Layer::Band {
            x: xs,
            lower,
            upper,
            colour,
            opacity,
        } => {
            let both: Vec<Option<(f64, f64)>> = lower
                .iter()
                .zip(upper)
                .map(|(l, u)| Some(((*l)?, (*u)?)))
                .collect();
            let mut run: Vec<(f64, (f64, f64))> = Vec::new();
            let flush = |run: &mut Vec<(f64, (f64, f64))>| -> Result<(), FigureError> {
                if run.len() >= 2 {
                    let outline: Vec<(f64, f64)> = run
                        .iter()
                        .map(|(x, (_, u))| (*x, *u))
                        .chain(run.iter().rev().map(|(x, (l, _))| (*x, *l)))
                        .collect();
                    area.draw(&Polygon::new(outline, colour.mix(*opacity).filled()))?;
                }
                run.clear();
                Ok(())
            };
            for (x, b) in xs.iter().zip(both) {
                match b {
                    Some(b) => run.push((*x, b)),
                    None => flush(&mut run)?,
                }
            }
            flush(&mut run)?;
        }
        Layer::Rule { y: at, colour } => {
            area.draw(&PathElement::new(
                vec![(x.lo, *at), (x.hi, *at)],
                colour.stroke_width(1),
            ))?;
        }
        Layer::Line { series, stroke } => {
            for run in series.runs() {
                if run.len() == 1 {
                    // A lone point between gaps would not show as a line.
                    area.draw(&Circle::new(run[0], stroke.width, stroke.colour.filled()))?;
                } else {
                    stroke.draw(area, run)?;
                }
            }
        }
        Layer::Points {
            series,
            colour,
            filled,
        } => {
            for run in series.runs() {
                for p in run {
                    let style = if *filled {
                        colour.filled()
                    } else {
                        colour.stroke_width(2)
                    };
                    area.draw(&Circle::new(p, 4, style))?;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_breaks_into_runs_at_its_gaps() {
        let s = Series::new(
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            vec![
                Some(1.0),
                Some(2.0),
                None,
                Some(f64::NAN),
                Some(5.0),
                Some(6.0),
            ],
        );
        assert_eq!(
            s.runs(),
            vec![vec![(0.0, 1.0), (1.0, 2.0)], vec![(4.0, 5.0), (5.0, 6.0)]]
        );
    }

    #[test]
    fn the_y_range_holds_every_layer_and_is_never_flat() {
        let flat = Chart::new("", (200, 100), Span::new(0.0, 1.0)).layer(Layer::Line {
            series: Series::new(vec![0.0, 1.0], vec![Some(90.0), Some(90.0)]),
            stroke: super::super::STUDENT,
        });
        let mut flat = flat;
        flat.min_y_width = 10.0;
        let y = flat.y_span();
        assert!(
            y.lo < 85.0 && y.hi > 95.0 && (y.centre() - 90.0).abs() < 1e-9,
            "{y:?}"
        );
        let with_band = flat.clone().layer(Layer::Band {
            x: vec![0.0, 1.0],
            lower: vec![Some(60.0), None],
            upper: vec![Some(120.0), None],
            colour: super::super::VERMILLION,
            opacity: 0.2,
        });
        let y = with_band.y_span();
        assert!(y.lo < 60.0 && y.hi > 120.0, "{y:?}");
    }
}
