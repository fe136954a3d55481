//! Which picture a file name asks for, and writing it: the SVG as drawn, or rasterised to PNG.
//! PNG needs the cargo feature `png` (on by default: resvg and its fonts); a build without it
//! refuses a `.png` name up front, saying so, as it refuses any other name it cannot write.

use std::path::Path;

/// The picture formats `--plot` writes, chosen by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

/// What the refusal of a name says the choices are.
#[cfg(feature = "png")]
pub const SUPPORTED: &str = "FILE.svg (SVG) or FILE.png (PNG)";
#[cfg(not(feature = "png"))]
pub const SUPPORTED: &str = "FILE.svg (SVG; this build has no PNG)";

/// The format a plot's file name asks for: `.svg` or `.png`, in any case (`x.PNG` is a PNG).
/// Any other name is refused with a message naming the formats, so that nothing is lost to a
/// picture written in a format the name does not say.
/// Without the feature `png`, a `.png` name is refused so, naming the feature.
pub fn format_of(path: &Path) -> Result<Format, String> {
    format_for(path, cfg!(feature = "png"))
}

/// `format_of` for a build with or without PNG support (`png`), so that both are tested.
fn format_for(path: &Path, png: bool) -> Result<Format, String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") if png => Ok(Format::Png),
        Some("png") => Err(no_png(path)),
        Some(other) => Err(format!(
            "--plot {}: armc draws plots as {SUPPORTED}, not .{other}; the format follows the file name",
            path.display()
        )),
        None => Err(format!(
            "--plot {}: the name has no extension; armc draws plots as {SUPPORTED}, chosen by the file name",
            path.display()
        )),
    }
}

/// The refusal of a `.png` name by a build without the feature `png`.
fn no_png(path: &Path) -> String {
    format!(
        "--plot {}: this build of armc has no PNG support (it was built without the cargo feature `png`, \
         which is on by default); write FILE.svg, or build armc with `--features png`",
        path.display()
    )
}

/// Writes an SVG document to `path` in the format its name asks for.
pub fn write(svg: &str, path: &Path) -> Result<(), String> {
    let bytes = match format_of(path)? {
        Format::Svg => svg.as_bytes().to_vec(),
        #[cfg(feature = "png")]
        Format::Png => rasterise(svg)?,
        #[cfg(not(feature = "png"))]
        Format::Png => return Err(no_png(path)),
    };
    crate::files::write_whole(path, &bytes).map_err(|e| e.to_string())
}

/// The SVG as a PNG of the same size in pixels, its text set in a sans-serif font of the system
/// (read from the font folders directly: no fontconfig). Without any font the text is left out.
#[cfg(feature = "png")]
pub fn rasterise(svg: &str) -> Result<Vec<u8>, String> {
    use resvg::{tiny_skia, usvg};
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_system_fonts();
    let preferred = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "Arial", "Helvetica"];
    let family = preferred
        .iter()
        .map(|f| f.to_string())
        .find(|f| fonts.faces().any(|face| face.families.iter().any(|(name, _)| name == f)))
        .or_else(|| fonts.faces().next().and_then(|face| face.families.first().map(|(n, _)| n.clone())));
    let mut opt = usvg::Options::default();
    if let Some(family) = family {
        fonts.set_sans_serif_family(family.clone());
        opt.font_family = family;
    }
    opt.fontdb = std::sync::Arc::new(fonts);
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| format!("cannot rasterise the plot: {e}"))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("cannot rasterise a plot of {} × {} pixels", size.width(), size.height()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| format!("cannot encode the PNG: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_chooses_the_format_in_any_case() {
        assert_eq!(format_of(Path::new("a/b.svg")), Ok(Format::Svg));
        assert_eq!(format_of(Path::new("a/b.SVG")), Ok(Format::Svg));
        #[cfg(feature = "png")]
        assert_eq!(format_of(Path::new("b.PNG")), Ok(Format::Png));
        for bad in ["x.pdf", "x", "x.svg.gz", ".png"] {
            let e = format_of(Path::new(bad)).unwrap_err();
            assert!(e.contains(".svg") && e.contains(bad), "{bad}: {e}");
            #[cfg(feature = "png")]
            assert!(e.contains(".png"), "{bad}: {e}");
        }
    }

    /// Without the feature, a `.png` name is refused before anything is drawn, naming the feature.
    #[test]
    fn a_build_without_png_refuses_a_png_name_naming_the_feature() {
        for name in ["plot.png", "b.PNG"] {
            let e = format_for(Path::new(name), false).unwrap_err();
            assert!(e.contains(name) && e.contains("no PNG support") && e.contains("feature `png`"), "{e}");
            assert_eq!(format_for(Path::new(name), true), Ok(Format::Png));
            #[cfg(not(feature = "png"))]
            assert_eq!(write("<svg/>", Path::new(name)), Err(e));
        }
        assert_eq!(format_for(Path::new("a.svg"), false), Ok(Format::Svg));
        assert!(format_for(Path::new("a.pdf"), false).is_err());
    }

    #[cfg(feature = "png")]
    #[test]
    fn a_small_svg_rasterises_to_a_png_of_its_size() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="30"><rect x="5" y="5" width="10" height="10" fill="black"/></svg>"#;
        let png = rasterise(svg).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 40);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 30);
    }
}
