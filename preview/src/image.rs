//! Rendered pictures: 8-bit RGBA, top row first; PNG output (one frame or
//! an animated PNG), and the comparison the golden tests report.

use std::io::Write;

#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// RGBA, row 0 at the top.
    pub pixels: Vec<[u8; 4]>,
}

impl Image {
    pub fn new(width: u32, height: u32, fill: [u8; 4]) -> Image {
        Image { width, height, pixels: vec![fill; (width * height) as usize] }
    }

    fn bytes(&self, opaque: bool) -> Vec<u8> {
        self.pixels.iter().flat_map(|p| [p[0], p[1], p[2], if opaque { 255 } else { p[3] }]).collect()
    }

    /// PNG bytes. Viewers composite alpha over white, which makes a
    /// shader's coverage look washed out, so `opaque` writes alpha = 255.
    pub fn png(&self, opaque: bool) -> Result<Vec<u8>, String> {
        encode(&[self], opaque, 0.0)
    }
}

/// One PNG of `frames` (an animated PNG when there are several, each shown
/// `1 / fps` seconds).
pub fn encode(frames: &[&Image], opaque: bool, fps: f64) -> Result<Vec<u8>, String> {
    let first = frames.first().ok_or("no frames")?;
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, first.width, first.height);
        e.set_color(png::ColorType::Rgba);
        e.set_depth(png::BitDepth::Eight);
        if frames.len() > 1 {
            e.set_animated(frames.len() as u32, 0).map_err(|e| e.to_string())?;
            let ms = (1000.0 / fps.max(0.001)).round().clamp(1.0, 65535.0) as u16;
            e.set_frame_delay(ms, 1000).map_err(|e| e.to_string())?;
        }
        let mut w = e.write_header().map_err(|e| e.to_string())?;
        for f in frames {
            w.write_image_data(&f.bytes(opaque)).map_err(|e| e.to_string())?;
        }
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Writes `bytes` to `path` through a temporary file in the same directory,
/// so a reader never sees half a picture.
pub fn write_file(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result =
        std::fs::File::create(&tmp).and_then(|mut f| f.write_all(bytes)).and_then(|_| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// How far two pictures are apart, in 8-bit levels over every channel.
#[derive(Clone, Debug)]
pub struct Difference {
    pub max: u8,
    /// The 99.9th percentile of the per-pixel maximum over channels.
    pub p999: u8,
    /// Pixels differing by more than 2 levels.
    pub over2: usize,
    /// The per-pixel difference, amplified ×8 (white beyond 32 levels), for
    /// looking at where two renderings disagree.
    pub image: Image,
    /// The per-pixel maximum over channels, in levels.
    pub levels: Vec<u8>,
}

impl Difference {
    /// A heat map of the difference: black where equal, then blue, red,
    /// yellow and white from 1, 2, 4 and 8 levels up (each step doubles).
    pub fn heatmap(&self) -> Image {
        let ramp = |d: u8| -> [u8; 4] {
            match d {
                0 => [0, 0, 0, 255],
                1 => [0, 0, 160, 255],
                2..=3 => [200, 0, 0, 255],
                4..=7 => [255, 200, 0, 255],
                _ => [255, 255, 255, 255],
            }
        };
        Image {
            width: self.image.width,
            height: self.image.height,
            pixels: self.levels.iter().map(|&d| ramp(d)).collect(),
        }
    }
}

/// `None` when the sizes differ.
pub fn compare(a: &Image, b: &Image) -> Option<Difference> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    let per_pixel: Vec<u8> =
        a.pixels.iter().zip(&b.pixels).map(|(p, q)| (0..4).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0)).collect();
    let mut sorted = per_pixel.clone();
    sorted.sort_unstable();
    let at = ((sorted.len() as f64 * 0.999).ceil() as usize).clamp(1, sorted.len().max(1)) - 1;
    let image = Image {
        width: a.width,
        height: a.height,
        pixels: per_pixel
            .iter()
            .map(|&d| {
                let v = d.saturating_mul(8);
                [v, v, v, 255]
            })
            .collect(),
    };
    Some(Difference {
        max: sorted.last().copied().unwrap_or(0),
        p999: sorted.get(at).copied().unwrap_or(0),
        over2: per_pixel.iter().filter(|&&d| d > 2).count(),
        image,
        levels: per_pixel,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_percentile_ignores_a_few_outliers() {
        let a = Image::new(100, 100, [10, 10, 10, 255]);
        let mut b = a.clone();
        for p in b.pixels.iter_mut().take(5) {
            p[1] = 200;
        }
        for p in b.pixels.iter_mut().skip(50).take(20) {
            p[2] = 12;
        }
        let d = compare(&a, &b).unwrap();
        assert_eq!((d.max, d.p999, d.over2), (190, 2, 5));
        assert_eq!(d.image.pixels[0], [255, 255, 255, 255]);
        let heat = d.heatmap();
        assert_eq!((heat.pixels[0], heat.pixels[50], heat.pixels[99]), ([255; 4], [200, 0, 0, 255], [0, 0, 0, 255]));
        assert!(compare(&a, &Image::new(1, 1, [0; 4])).is_none());
    }

    #[test]
    fn animations_are_one_png() {
        let frames = [Image::new(2, 2, [255, 0, 0, 128]), Image::new(2, 2, [0, 255, 0, 128])];
        let bytes = encode(&frames.iter().collect::<Vec<_>>(), true, 24.0).unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info().unwrap();
        assert_eq!(reader.info().animation_control().map(|c| c.num_frames), Some(2));
    }
}
