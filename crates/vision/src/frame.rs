//! One capture's images, and their PNG files: the colour as 8-bit RGB, the depth as 16-bit
//! grey in millimetres (0: no return).

use crate::camera::View;

/// A capture's pixels, row by row from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Colour, 8 bits per channel.
    pub rgb: Vec<[u8; 3]>,
    /// Depth (z in the optical frame), m; 0 where nothing was within range.
    pub depth_m: Vec<f32>,
}

impl Frame {
    /// A black frame with no returns.
    pub fn empty(width_px: u32, height_px: u32) -> Self {
        let n = width_px as usize * height_px as usize;
        Self {
            width_px,
            height_px,
            rgb: vec![[0; 3]; n],
            depth_m: vec![0.0; n],
        }
    }

    /// The index of pixel `(i, j)` in the buffers.
    pub fn index(&self, i: u32, j: u32) -> usize {
        j as usize * self.width_px as usize + i as usize
    }

    /// The colour image as PNG bytes (8-bit RGB).
    pub fn rgb_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let data: Vec<u8> = self.rgb.iter().flatten().copied().collect();
        encode(
            self.width_px,
            self.height_px,
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            &data,
        )
    }

    /// The depth image as PNG bytes: 16-bit grey, millimetres (rounded, at most 65535), 0
    /// where there was no return.
    pub fn depth_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let data: Vec<u8> = self
            .depth_m
            .iter()
            .flat_map(|d| {
                let mm = (f64::from(*d) * 1000.0).round().clamp(0.0, 65535.0) as u16;
                mm.to_be_bytes()
            })
            .collect();
        encode(
            self.width_px,
            self.height_px,
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            &data,
        )
    }
}

fn encode(
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(color);
        encoder.set_depth(depth);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(data)?;
    }
    Ok(bytes)
}

/// A frame with the view it was taken from: what perception needs to fit cubes to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    /// The camera's name in the scene.
    pub camera: String,
    /// Simulated time of the capture, s.
    pub time_s: f64,
    /// Where the camera was and what it resolves.
    pub view: View,
    /// The pixels.
    pub frame: Frame,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_png_holds_millimetres_in_16_bits() {
        let mut frame = Frame::empty(3, 2);
        let (last, first) = (frame.index(2, 1), frame.index(0, 0));
        frame.depth_m[last] = 1.2345;
        frame.rgb[first] = [255, 0, 7];
        let bytes = frame.depth_png().expect("encodes");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("a size")];
        let info = reader.next_frame(&mut buf).expect("a frame");
        assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
        let last = u16::from_be_bytes([buf[10], buf[11]]);
        assert_eq!(last, 1235);
        assert_eq!(u16::from_be_bytes([buf[0], buf[1]]), 0);
        let rgb = frame.rgb_png().expect("encodes");
        assert_eq!(&rgb[..8], b"\x89PNG\r\n\x1a\n");
    }
}
