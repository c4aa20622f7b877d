//! PNG encoding of a read-back frame.

use crate::error::{GpuError, Result};

/// RGBA8 pixels (rows top to bottom) as a PNG file's bytes.
///
/// # Errors
/// `Surface` when the pixel count does not match or encoding fails.
pub fn encode_png(rgba: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    if rgba.len() as u64 != 4 * width as u64 * height as u64 {
        return Err(GpuError::Surface(format!("{} bytes are not {width}x{height} RGBA pixels", rgba.len())));
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let bad = |e: png::EncodingError| GpuError::Surface(format!("encoding the PNG: {e}"));
        let mut writer = enc.write_header().map_err(bad)?;
        writer.write_image_data(rgba).map_err(bad)?;
        writer.finish().map_err(bad)?;
    }
    Ok(out)
}
