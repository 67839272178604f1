//! Chart text: the app's font (found by the engine, see
//! [`engine::text::app_font`]) registered with plotters' ab_glyph text once
//! per process.

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

/// The family the font is registered as: the one plotters' default text
/// styles ask for, so axis labels need no explicit font.
pub(crate) const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// `None` when charts get text; otherwise a one-line notice saying that
/// charts are drawn without text, and why. The first call (or the first
/// chart) registers the font; later calls give the same answer.
pub fn font_notice() -> Option<&'static str> {
    registered().as_ref().err().map(String::as_str)
}

/// Whether chart text can be drawn.
pub(crate) fn text_available() -> bool {
    registered().is_ok()
}

fn registered() -> &'static Result<(), String> {
    REGISTERED.get_or_init(|| {
        let without = |why: &str| format!("{why}; charts are drawn without text");
        let font = engine::text::app_font().map_err(without)?;
        register_font(FAMILY, FontStyle::Normal, font.bytes)
            .map_err(|_| without(&format!("{} is not a TrueType/OpenType font", font.path.display())))
    })
}
