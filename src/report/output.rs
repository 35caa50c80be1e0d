//! Pixel buffers, PNG encoding and atomic file writes.

use std::path::Path;

use base64::Engine;

use super::ReportError;

/// An RGB8 pixel buffer, edited pixel by pixel.
pub struct Canvas {
    /// Width (px).
    pub w: u32,
    /// Height (px).
    pub h: u32,
    /// RGB bytes, row-major from the top-left.
    pub buf: Vec<u8>,
}

impl Canvas {
    /// A white canvas.
    pub fn new(w: u32, h: u32) -> Self {
        Self {
            w,
            h,
            buf: vec![255; (w * h * 3) as usize],
        }
    }

    /// Sets one pixel (ignored outside the canvas).
    pub fn put(&mut self, x: i32, y: i32, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.w && (y as u32) < self.h {
            let i = ((y as u32 * self.w + x as u32) * 3) as usize;
            self.buf[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Copies a `w` x `h` block of pixels with its top-left at (`x0`, `y0`).
    pub fn blit(&mut self, x0: i32, y0: i32, w: usize, pixels: &[[u8; 3]]) {
        for (i, p) in pixels.iter().enumerate() {
            self.put(x0 + (i % w) as i32, y0 + (i / w) as i32, *p);
        }
    }

    /// Encodes the canvas as PNG.
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        encode_png(self.w, self.h, &self.buf)
    }
}

/// Encodes RGB8 pixels as PNG.
pub fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Encodes 8-bit palette indices as an indexed PNG (`palette` has at most 256 RGB entries).
pub fn encode_indexed_png(
    w: u32,
    h: u32,
    idx: &[u8],
    palette: &[[u8; 3]],
) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(idx).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Base64 (standard alphabet) of `bytes`.
pub fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// [`crate::output::write_atomic`] (the project's one atomic writer), with the report's error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    crate::output::write_atomic(path, bytes).map_err(|e| ReportError::io(e.path, e.source))
}

/// Writes every `(path, bytes)` with [`write_atomic`], each on its own thread so that the
/// `fsync`s overlap. All writes finish; the first failure in the order of `files` is returned.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), ReportError> {
    std::thread::scope(|s| {
        let writers: Vec<_> = files
            .iter()
            .map(|&(path, bytes)| s.spawn(move || write_atomic(path, bytes)))
            .collect();
        writers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect::<Vec<_>>()
            .into_iter()
            .collect()
    })
}
