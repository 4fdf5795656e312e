//! What the terminal can show: full colour, the 16 base colours, or no colour at all
//! (`NO_COLOR`). The widgets draw with the base colours and a few modifiers; the
//! finished frame is then brought to what the terminal takes, in one pass, so that no
//! widget has to know.
//!
//! Without colour the terminal must never be sent a colour: crossterm honours
//! `NO_COLOR` by writing its colour sequences empty (`ESC[;m`), which resets every
//! attribute, reverse video included; a frame with no colour in it makes the backend
//! send none. What colour alone told is then told by reverse video (a filled span
//! or badge), bold and underline (the selection) and text (the student's and the
//! teacher's lines are labelled).

use ratatui::buffer::Buffer;
use ratatui::style::{Color, Modifier};

/// The colours a terminal takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorMode {
    /// 256 colours or more.
    #[default]
    Full,
    /// Only the 16 base colours (the terminal says no more).
    Basic,
    /// `NO_COLOR`: modifiers only.
    None,
}

/// The grey labels are drawn in where the terminal has 256 colours: readable on dark
/// and light backgrounds alike (the base palette's dark grey is the background colour
/// of some common palettes).
const LABEL_GREY: Color = Color::Indexed(244);

impl ColorMode {
    /// From the environment: `NO_COLOR` (set and not empty) wins; `COLORTERM`
    /// truecolor or 24bit, or a `TERM` naming 256 colours, give full colour; any other
    /// terminal gets the 16 base colours.
    pub fn from_env() -> Self {
        let var = |name: &str| std::env::var(name).ok();
        Self::detect(
            var("NO_COLOR").as_deref(),
            var("TERM").as_deref(),
            var("COLORTERM").as_deref(),
        )
    }

    pub fn detect(no_color: Option<&str>, term: Option<&str>, colorterm: Option<&str>) -> Self {
        if no_color.is_some_and(|v| !v.is_empty()) {
            return ColorMode::None;
        }
        let truecolor = colorterm.is_some_and(|c| {
            let c = c.to_ascii_lowercase();
            c == "truecolor" || c == "24bit"
        });
        let many = term.is_some_and(|t| t.contains("256color") || t.contains("direct"));
        if truecolor || many {
            ColorMode::Full
        } else {
            ColorMode::Basic
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ColorMode::Full => "256 colours",
            ColorMode::Basic => "16 colours",
            ColorMode::None => "no colour (NO_COLOR)",
        }
    }

    /// Brings a drawn frame to what the terminal takes.
    pub fn finish(self, buf: &mut Buffer) {
        for cell in buf.content.iter_mut() {
            let (fg, bg, modifier) = self.cell(cell.fg, cell.bg, cell.modifier);
            cell.fg = fg;
            cell.bg = bg;
            cell.modifier = modifier;
        }
    }

    fn cell(self, fg: Color, bg: Color, modifier: Modifier) -> (Color, Color, Modifier) {
        match self {
            ColorMode::Full => (
                if fg == Color::DarkGray {
                    LABEL_GREY
                } else {
                    fg
                },
                if bg == Color::DarkGray {
                    LABEL_GREY
                } else {
                    bg
                },
                modifier,
            ),
            ColorMode::Basic => {
                // A badge on grey (black on dark grey) is shown in reverse video.
                if bg == Color::DarkGray {
                    return (Color::Reset, Color::Reset, modifier | Modifier::REVERSED);
                }
                let fg = match fg {
                    Color::DarkGray => Color::Reset,
                    other => basic(other),
                };
                (fg, basic(bg), modifier)
            }
            ColorMode::None => {
                // A filled span or badge keeps its fill as reverse video.
                let filled = !matches!(bg, Color::Reset) && !modifier.contains(Modifier::REVERSED);
                let modifier = if filled {
                    modifier | Modifier::REVERSED
                } else {
                    modifier
                };
                (Color::Reset, Color::Reset, modifier)
            }
        }
    }
}

/// The nearest of the 16 base colours.
fn basic(color: Color) -> Color {
    match color {
        Color::Rgb(r, g, b) => nearest_base(r, g, b),
        Color::Indexed(i) if i < 16 => BASE[i as usize].0,
        Color::Indexed(i) if i >= 232 => {
            let level = 8 + 10 * (i - 232);
            nearest_base(level, level, level)
        }
        Color::Indexed(i) => {
            let i = i - 16;
            let step = |v: u8| if v == 0 { 0 } else { 55 + 40 * v };
            nearest_base(step(i / 36), step((i / 6) % 6), step(i % 6))
        }
        other => other,
    }
}

const BASE: [(Color, [u8; 3]); 16] = [
    (Color::Black, [0, 0, 0]),
    (Color::Red, [205, 0, 0]),
    (Color::Green, [0, 205, 0]),
    (Color::Yellow, [205, 205, 0]),
    (Color::Blue, [0, 0, 238]),
    (Color::Magenta, [205, 0, 205]),
    (Color::Cyan, [0, 205, 205]),
    (Color::Gray, [229, 229, 229]),
    (Color::DarkGray, [127, 127, 127]),
    (Color::LightRed, [255, 0, 0]),
    (Color::LightGreen, [0, 255, 0]),
    (Color::LightYellow, [255, 255, 0]),
    (Color::LightBlue, [92, 92, 255]),
    (Color::LightMagenta, [255, 0, 255]),
    (Color::LightCyan, [0, 255, 255]),
    (Color::White, [255, 255, 255]),
];

fn nearest_base(r: u8, g: u8, b: u8) -> Color {
    let d = |c: [u8; 3]| {
        let sq = |a: u8, b: u8| (i32::from(a) - i32::from(b)).pow(2);
        sq(c[0], r) + sq(c[1], g) + sq(c[2], b)
    };
    // Dark grey is never chosen: it is what makes labels unreadable.
    BASE.iter()
        .filter(|(c, _)| *c != Color::DarkGray)
        .min_by_key(|(_, rgb)| d(*rgb))
        .map_or(Color::Reset, |(c, _)| *c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::layout::Rect;
    use ratatui::style::Style;

    #[test]
    fn no_color_wins_and_the_terminal_names_its_colours() {
        assert_eq!(
            ColorMode::detect(Some("1"), Some("xterm-256color"), None),
            ColorMode::None
        );
        // An empty NO_COLOR does not count (no-color.org).
        assert_eq!(
            ColorMode::detect(Some(""), Some("xterm-256color"), None),
            ColorMode::Full
        );
        assert_eq!(
            ColorMode::detect(None, Some("xterm"), Some("truecolor")),
            ColorMode::Full
        );
        assert_eq!(
            ColorMode::detect(None, Some("xterm"), None),
            ColorMode::Basic
        );
        assert_eq!(
            ColorMode::detect(None, Some("linux"), None),
            ColorMode::Basic
        );
        assert_eq!(ColorMode::detect(None, None, None), ColorMode::Basic);
    }

    #[test]
    fn without_colour_no_cell_keeps_a_colour_and_fills_become_reverse_video() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 4, 1));
        buf.set_string(0, 0, "a", Style::new().fg(Color::Red));
        buf.set_string(1, 0, "b", Style::new().fg(Color::Black).bg(Color::Cyan));
        buf.set_string(
            2,
            0,
            "c",
            Style::new()
                .fg(Color::White)
                .add_modifier(Modifier::REVERSED),
        );
        ColorMode::None.finish(&mut buf);
        assert!(
            buf.content
                .iter()
                .all(|c| c.fg == Color::Reset && c.bg == Color::Reset)
        );
        assert!(buf[(1, 0)].modifier.contains(Modifier::REVERSED));
        assert!(buf[(2, 0)].modifier.contains(Modifier::REVERSED));
        assert!(!buf[(0, 0)].modifier.contains(Modifier::REVERSED));
    }

    #[test]
    fn sixteen_colours_only_and_no_dark_grey_labels() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 3, 1));
        buf.set_string(0, 0, "a", Style::new().fg(Color::DarkGray));
        buf.set_string(1, 0, "b", Style::new().fg(Color::Rgb(250, 10, 10)));
        buf.set_string(2, 0, "c", Style::new().fg(Color::Indexed(244)));
        ColorMode::Basic.finish(&mut buf);
        assert_eq!(buf[(0, 0)].fg, Color::Reset);
        assert_eq!(buf[(1, 0)].fg, Color::LightRed);
        assert_ne!(buf[(2, 0)].fg, Color::DarkGray);
        for c in &buf.content {
            assert!(!matches!(c.fg, Color::Rgb(..) | Color::Indexed(_)));
        }
    }
}
