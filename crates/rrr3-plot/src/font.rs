//! The bundled font (DejaVu Sans, Bitstream Vera licence; see `assets/`), registered with
//! plotters' `ab_glyph` text renderer so that no system font is needed at run time.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::PlotError;

/// The family name every figure uses; the bundled font is registered under it.
pub(crate) const FAMILY: &str = "sans-serif";

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the bundled font (once per process).
///
/// # Errors
/// [`PlotError::Font`] if the bundled bytes are not a font (a packaging bug).
pub(crate) fn ensure() -> Result<(), PlotError> {
    let ok = *REGISTERED.get_or_init(|| {
        let normal = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok();
        // Bold text falls back to the regular face (plotters' fallback for missing styles).
        normal
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font {
            name: "DejaVuSans.ttf",
        })
    }
}

/// The bundled font for the raster text renderer ([`crate::raster::Raster`]).
pub(crate) fn face() -> Result<ab_glyph::FontRef<'static>, PlotError> {
    ab_glyph::FontRef::try_from_slice(FONT).map_err(|_| PlotError::Font {
        name: "DejaVuSans.ttf",
    })
}
