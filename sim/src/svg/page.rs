//! The page around the plot: the `<svg>` element with its clip path, the white
//! background, title and subtitle; and the closing tag.

use std::fmt::{self, Write as _};

use super::format::{Esc, N};
use super::frame::Frame;
use super::style::{CLIP_ID, FONT, INK, LEFT, TOP};

/// Opens the document: `height` px tall, the clip path of the plot, title and subtitle.
pub(super) fn write_header(
    out: &mut String,
    f: &Frame,
    height: f64,
    title: &str,
    subtitle: &str,
) -> fmt::Result {
    writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT}">"#,
        w = N(f.width.ceil()),
        h = N(height.ceil())
    )?;
    writeln!(out, "<title>{}</title>", Esc(title))?;
    writeln!(
        out,
        r#"<defs><clipPath id="{CLIP_ID}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        N(LEFT),
        N(TOP),
        N(f.pw),
        N(f.ph)
    )?;
    writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
    writeln!(
        out,
        r#"<text class="title" x="{}" y="26" font-size="18" font-weight="bold" fill="{INK}">{}</text>"#,
        N(LEFT),
        Esc(title)
    )?;
    writeln!(
        out,
        r##"<text class="subtitle" x="{}" y="47" font-size="13" fill="#555555">{}</text>"##,
        N(LEFT),
        Esc(subtitle)
    )
}

/// Closes the document.
pub(super) fn write_footer(out: &mut String) -> fmt::Result {
    out.push_str("</svg>\n");
    Ok(())
}
