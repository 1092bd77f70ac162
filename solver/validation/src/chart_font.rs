//! The font of every chart, PNG or SVG: DejaVu Sans, embedded (`assets/DejaVuSans.ttf`, with
//! its licence beside it), registered with plotters as `"sans-serif"`. plotters' bitmap
//! backend draws no text without a font, so a PNG chart had no title, labels or tick values;
//! with it the same chart code draws both formats on a machine without fonts.

use std::sync::Once;

use plotters::style::FontStyle;

static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Register the chart font (once per process; later calls do nothing). Call it before drawing.
pub fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // A fixed, tested file: failing to parse it is a build defect, reported on stderr
            // rather than stopping a chart.
            if plotters::style::register_font("sans-serif", style, DEJAVU_SANS).is_err() {
                eprintln!("warning: the embedded chart font did not load; charts will have no text");
            }
        }
    });
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_embedded_font_parses_and_measures_text() {
        super::register();
        let font = plotters::style::FontDesc::new(plotters::style::FontFamily::SansSerif, 12.0, plotters::style::FontStyle::Normal);
        let (w, h) = font.box_size("torque (N m)").expect("the registered font measures text");
        assert!(w > 40 && h > 5, "text box {w} x {h} px");
    }
}
