//! A hand-drawn 5x7 bitmap font with just the legend's characters: the
//! digits, '.', '-', 'e', ' ', the letters of "cd/m2" and "lux", and 'h'
//! and '%' for the annual plots (`output::annual`). Rows
//! top to bottom, bit 4 the leftmost column (the classic HD44780 cell).

/// The glyph width and height in font pixels; glyphs sit one column apart.
pub const W: u32 = 5;
pub const H: u32 = 7;

fn glyph(c: char) -> Option<[u8; 7]> {
    Some(match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        'e' => [0, 0, 0x0E, 0x11, 0x1F, 0x10, 0x0E],
        'c' => [0, 0, 0x0E, 0x10, 0x10, 0x11, 0x0E],
        'd' => [0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        'm' => [0, 0, 0x1A, 0x15, 0x15, 0x11, 0x11],
        'l' => [0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'u' => [0, 0, 0x11, 0x11, 0x11, 0x13, 0x0D],
        'x' => [0, 0, 0x11, 0x0A, 0x04, 0x0A, 0x11],
        'h' => [0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11],
        '%' => [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03],
        ' ' => [0; 7],
        _ => return None,
    })
}

/// The width of `text` in font pixels (one blank column between glyphs).
pub fn width(text: &str) -> u32 {
    let n = text.chars().count() as u32;
    if n == 0 {
        0
    } else {
        n * (W + 1) - 1
    }
}

/// Calls `set(x, y)` for every lit font pixel of `text`, its top-left
/// corner at the origin, each font pixel `scale` x `scale` image pixels.
/// Characters outside the font draw as a blank.
pub fn draw(text: &str, scale: u32, mut set: impl FnMut(u32, u32)) {
    for (i, c) in text.chars().enumerate() {
        let rows = glyph(c).unwrap_or([0; 7]);
        let x0 = i as u32 * (W + 1) * scale;
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..W {
                if bits & (1 << (W - 1 - col)) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            set(x0 + col * scale + dx, r as u32 * scale + dy);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every character a label or unit can hold has a glyph, and '1' is
    /// drawn where its bits say.
    #[test]
    fn glyphs_cover_the_labels() {
        for c in "0123456789.-e cd/m2lux%h".chars() {
            assert!(glyph(c).is_some(), "{c:?}");
        }
        let mut lit = Vec::new();
        draw("1", 1, |x, y| lit.push((x, y)));
        assert_eq!(lit.len(), 1 + 2 + 4 + 3);
        assert!(lit.contains(&(2, 0)) && lit.contains(&(1, 1)));
        assert_eq!(width("lux"), 17);
    }
}
