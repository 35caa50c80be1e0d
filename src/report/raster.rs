//! SVG to pixels: every figure is drawn once, as SVG, and its PNG is that SVG rasterised by
//! resvg, its text shaped (rustybuzz) in the bundled DejaVu Sans and no other font, so the PNG
//! and the SVG show the same figure on every machine. (plotters' own bitmap text placed each
//! glyph at a rounded advance: "obstade", "M TPM", decimal points at mid-height.)
//!
//! A figure with raster parts (a heatmap, the searched footprint) is an SVG whose `<image>`s
//! lie under its vector layer; rasterised, the images' pixels are laid first, 1:1 at whole
//! pixels, and the vector layer is drawn over them, as an SVG renderer shows the file.

use std::sync::{Arc, OnceLock};

use resvg::tiny_skia;
use resvg::usvg;

use super::output::{Canvas, b64, encode_png};

/// The font database: the bundled font alone, as every generic family.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(super::palette::FONT.to_vec());
        let family = db
            .faces()
            .next()
            .and_then(|f| f.families.first().map(|(name, _)| name.clone()))
            .unwrap_or_else(|| "DejaVu Sans".into());
        db.set_sans_serif_family(family.clone());
        db.set_serif_family(family.clone());
        db.set_monospace_family(family.clone());
        db.set_cursive_family(family.clone());
        db.set_fantasy_family(family);
        Arc::new(db)
    })
    .clone()
}

fn options() -> usvg::Options<'static> {
    usvg::Options {
        fontdb: fonts(),
        font_family: "DejaVu Sans".into(),
        ..usvg::Options::default()
    }
}

/// A raster laid under a figure's vector layer: RGB pixels with their top-left corner.
pub struct Layer {
    /// Left edge (px).
    pub x: i32,
    /// Top edge (px).
    pub y: i32,
    /// Width (px).
    pub w: usize,
    /// Pixels, row-major, `w` a row.
    pub pixels: Vec<[u8; 3]>,
}

impl Layer {
    fn h(&self) -> usize {
        self.pixels.len() / self.w.max(1)
    }

    /// The `<image>` element showing this layer.
    fn image(&self) -> Result<String, String> {
        let rgb: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        let png = encode_png(self.w as u32, self.h() as u32, &rgb)?;
        Ok(format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
             image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" \
             href=\"data:image/png;base64,{}\"/>\n",
            self.x,
            self.y,
            self.w,
            self.h(),
            b64(&png)
        ))
    }
}

/// Where an SVG's content starts: after its opening `<svg ...>` tag.
fn content_start(svg: &str) -> Result<usize, String> {
    let open = svg.find("<svg").ok_or("no <svg> element")?;
    let end = svg[open..].find('>').ok_or("unclosed <svg> tag")?;
    Ok(open + end + 1)
}

/// The SVG file of a figure whose vector layer is `vector` (drawn with no background) over a
/// white background and `layers`.
pub fn with_layers(vector: &str, (w, h): (u32, u32), layers: &[Layer]) -> Result<String, String> {
    let at = content_start(vector)?;
    let mut out = String::with_capacity(vector.len() + layers.len() * 4096);
    out.push_str(&vector[..at]);
    out.push_str(&format!(
        "\n<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\" stroke=\"none\"/>\n"
    ));
    for l in layers {
        out.push_str(&l.image()?);
    }
    out.push_str(&vector[at..]);
    Ok(out)
}

/// Rasterise `svg` at `scale` over `under` (its own size times `scale`), or over white.
pub fn rasterise(svg: &str, scale: f32, under: Option<&Canvas>) -> Result<Canvas, String> {
    let tree = usvg::Tree::from_str(svg, &options()).map_err(|e| e.to_string())?;
    let size = tree.size();
    let (w, h) = (
        (size.width() * scale).round() as u32,
        (size.height() * scale).round() as u32,
    );
    let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or("empty figure")?;
    match under {
        Some(c) => {
            if (c.w, c.h) != (w, h) {
                return Err(format!("layers of {}x{} under a {w}x{h} figure", c.w, c.h));
            }
            for (px, rgb) in pixmap
                .data_mut()
                .chunks_exact_mut(4)
                .zip(c.buf.chunks_exact(3))
            {
                px.copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
            }
        }
        None => pixmap.fill(tiny_skia::Color::WHITE),
    }
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    // Opaque throughout (the background is), so premultiplied RGBA is plain RGB.
    let mut out = Canvas::new(w, h);
    for (rgb, px) in out
        .buf
        .chunks_exact_mut(3)
        .zip(pixmap.data().chunks_exact(4))
    {
        rgb.copy_from_slice(&px[..3]);
    }
    Ok(out)
}

/// Pixels of a figure's PNG per unit of its SVG: 2, so that the PNG stays sharp when zoomed
/// (a 900 x 560 figure is a 1800 x 1120 PNG).
pub const PNG_SCALE: u32 = 2;

/// The figure's PNG: `vector` rasterised over white and `layers` (each pixel of a layer
/// [`PNG_SCALE`] pixels a side), at [`PNG_SCALE`] px a unit.
pub fn figure_png(vector: &str, (w, h): (u32, u32), layers: &[Layer]) -> Result<Vec<u8>, String> {
    let k = PNG_SCALE as usize;
    let under = if layers.is_empty() {
        None
    } else {
        let mut c = Canvas::new(w * PNG_SCALE, h * PNG_SCALE);
        for l in layers {
            let mut big = Vec::with_capacity(l.pixels.len() * k * k);
            for row in l.pixels.chunks(l.w.max(1)) {
                let wide: Vec<[u8; 3]> = row
                    .iter()
                    .flat_map(|p| std::iter::repeat_n(*p, k))
                    .collect();
                for _ in 0..k {
                    big.extend_from_slice(&wide);
                }
            }
            c.blit(l.x * k as i32, l.y * k as i32, l.w * k, &big);
        }
        Some(c)
    };
    rasterise(vector, PNG_SCALE as f32, under.as_ref())?.to_png()
}

/// A line of text (black on white) rendered into a `w` x `h` gray-scale strip, 0 black to 255
/// white: `x` is the text's left edge and `baseline` its baseline (px).
pub fn text_strip(
    text: &str,
    (w, h): (u32, u32),
    (x, baseline): (f64, f64),
    size: f64,
) -> Result<Vec<u8>, String> {
    let svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\
<text xml:space=\"preserve\" x=\"{x}\" y=\"{baseline}\" font-family=\"sans-serif\" font-size=\"{size}\" fill=\"#000000\">{}</text></svg>",
        super::html::escape(text)
    );
    let c = rasterise(&svg, 1.0, None)?;
    Ok(c.buf.chunks_exact(3).map(|p| p[0]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Columns and rows holding ink (darker than mid-gray) of a gray-scale strip.
    fn ink(g: &[u8], w: usize) -> (Vec<usize>, Vec<usize>) {
        let mut cols: Vec<usize> = Vec::new();
        let mut rows: Vec<usize> = Vec::new();
        for (i, v) in g.iter().enumerate() {
            if *v < 128 {
                cols.push(i % w);
                rows.push(i / w);
            }
        }
        cols.sort_unstable();
        cols.dedup();
        rows.sort_unstable();
        rows.dedup();
        (cols, rows)
    }

    #[test]
    fn text_scales_with_its_size_glyph_for_glyph() {
        // Set at twice the size, a line is twice as wide, ink gap for ink gap: the advances are
        // the font's, not rounded per glyph.
        let text = "obstacle R_uav MTPM 4.30";
        let a = text_strip(text, (600, 40), (10.0, 28.0), 16.0).unwrap();
        let b = text_strip(text, (1200, 80), (20.0, 56.0), 32.0).unwrap();
        let (ca, _) = ink(&a, 600);
        let (cb, _) = ink(&b, 1200);
        let width = |c: &[usize]| (c[c.len() - 1] - c[0]) as f64;
        let ratio = width(&cb) / width(&ca);
        assert!((ratio - 2.0).abs() < 0.02, "width ratio {ratio}");
        // The blank columns between glyphs (runs of inkless columns) keep their places.
        let gaps = |c: &[usize]| -> Vec<f64> {
            c.windows(2)
                .filter(|p| p[1] - p[0] > 1)
                .map(|p| p[0] as f64 - c[0] as f64)
                .collect()
        };
        let (ga, gb) = (gaps(&ca), gaps(&cb));
        assert!(ga.len() >= 15, "glyphs run together: {} gaps", ga.len());
        let matched = ga
            .iter()
            .filter(|g| gb.iter().any(|h| (h / 2.0 - **g).abs() <= 1.5))
            .count();
        assert!(
            matched * 10 >= ga.len() * 9,
            "{matched} of {} gaps kept",
            ga.len()
        );
    }

    #[test]
    fn a_decimal_point_sits_on_the_baseline() {
        // "4.30": the point's ink is in the bottom fifth of the digits' height ("4·30" had it
        // at mid-height).
        let (w, h) = (200u32, 80u32);
        let g = text_strip("4.30", (w, h), (10.0, 60.0), 40.0).unwrap();
        let (cols, rows) = ink(&g, w as usize);
        let (top, bottom) = (rows[0], rows[rows.len() - 1]);
        // The point is the ink between the "4" and the "3": the second run of columns.
        let runs: Vec<(usize, usize)> = cols.iter().fold(Vec::new(), |mut r, &c| {
            match r.last_mut() {
                Some((_, end)) if c == *end + 1 => *end = c,
                _ => r.push((c, c)),
            }
            r
        });
        assert!(runs.len() >= 4, "{runs:?}");
        let (a, b) = runs[1];
        let dot_rows: Vec<usize> = (0..h as usize)
            .filter(|y| (a..=b).any(|x| g[y * w as usize + x] < 128))
            .collect();
        let dot_top = dot_rows[0];
        assert!(
            dot_top as f64 >= bottom as f64 - 0.2 * (bottom - top) as f64,
            "the point's top at row {dot_top}, digits {top}..{bottom}"
        );
    }

    #[test]
    fn layers_lie_under_the_vector_layer() {
        let vector = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"20\" height=\"10\" viewBox=\"0 0 20 10\">\n<rect x=\"10\" y=\"0\" width=\"10\" height=\"10\" fill=\"#000000\"/>\n</svg>";
        let layer = Layer {
            x: 5,
            y: 2,
            w: 10,
            pixels: vec![[255, 0, 0]; 10 * 4],
        };
        let svg = with_layers(vector, (20, 10), std::slice::from_ref(&layer)).unwrap();
        assert!(svg.find("<image").unwrap() < svg.find("fill=\"#000000\"").unwrap());
        let png = figure_png(vector, (20, 10), &[layer]).unwrap();
        let mut dec = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; dec.output_buffer_size().unwrap()];
        dec.next_frame(&mut buf).unwrap();
        // At PNG_SCALE px a unit: (x, y) in units is the pixel (k x, k y) and the k - 1 after.
        let k = PNG_SCALE as usize;
        let px = |x: usize, y: usize| &buf[(y * 20 * k + x) * 3..][..3];
        assert_eq!(px(0, 0), [255, 255, 255]);
        for (x, y) in [(6 * k, 3 * k), (5 * k, 2 * k), (10 * k - 1, 6 * k - 1)] {
            assert_eq!(px(x, y), [255, 0, 0], "({x}, {y}) in the layer");
        }
        assert_eq!(px(5 * k - 1, 2 * k), [255, 255, 255], "left of the layer");
        assert_eq!(px(12 * k, 3 * k), [0, 0, 0], "the vector layer is on top");
    }
}
