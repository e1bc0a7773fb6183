//! The PNG encoding of a plotters bitmap.

/// The PNG file of an RGB bitmap of `(w, h)` pixels, 8 bits a channel (what plotters'
/// `BitMapBackend::with_buffer` draws into).
pub fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_is_a_png_of_the_size_given() {
        let (w, h) = (3, 2);
        let pixels = vec![200u8; 3 * w as usize * h as usize];
        let bytes = encode_png(&pixels, (w, h)).unwrap_or_default();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{bytes:?}");
        // The IHDR chunk: width and height, big-endian, right after its tag.
        assert_eq!(&bytes[16..24], &[0, 0, 0, 3, 0, 0, 0, 2]);
        assert!(encode_png(&pixels[1..], (w, h)).is_err(), "a short buffer");
    }
}
