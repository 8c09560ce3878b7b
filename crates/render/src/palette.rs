//! Colours of the figures, all returned as linear RGBA (what [`crate::Frame`] takes).

/// Linear RGBA of an opaque sRGB colour given as bytes, e.g. `srgb(0xfd, 0xe7, 0x25)`.
pub fn srgb(r: u8, g: u8, b: u8) -> [f32; 4] {
    [decode(r), decode(g), decode(b), 1.0]
}

/// The floor of a 3D view, a light warm grey, opaque (the ambient occlusion shades it).
pub fn floor() -> [f32; 4] {
    srgb(0xe4, 0xe2, 0xdd)
}

/// Colour of horizontal layer `layer` of a deposit: light and dark sand alternate, so that the
/// strata show how the pile deforms.
pub fn strata(layer: usize) -> [f32; 4] {
    const SANDS: [[u8; 3]; 2] = [[0xe8, 0xc9, 0x8a], [0xa8, 0x7a, 0x48]];
    let [r, g, b] = SANDS[layer % SANDS.len()];
    srgb(r, g, b)
}

/// The viridis colormap (perceptually uniform, readable in grey) at `t` in `[0, 1]`, clamped;
/// for speeds, coordination numbers and other scalar fields. NaN maps to the low end.
pub fn viridis(t: f32) -> [f32; 4] {
    // matplotlib's viridis sampled at t = 0, 0.1, ..., 1 (sRGB), interpolated in between.
    const STOPS: [[u8; 3]; 11] = [
        [0x44, 0x01, 0x54],
        [0x48, 0x24, 0x75],
        [0x41, 0x44, 0x87],
        [0x35, 0x5f, 0x8d],
        [0x2a, 0x78, 0x8e],
        [0x21, 0x91, 0x8c],
        [0x22, 0xa8, 0x84],
        [0x44, 0xbf, 0x70],
        [0x7a, 0xd1, 0x51],
        [0xbd, 0xdf, 0x26],
        [0xfd, 0xe7, 0x25],
    ];
    let x = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * (STOPS.len() - 1) as f32;
    let i = (x as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let channel = |k: usize| {
        let (lo, hi) = (f32::from(STOPS[i][k]), f32::from(STOPS[i + 1][k]));
        srgb_to_linear((lo + (hi - lo) * f) / 255.0)
    };
    [channel(0), channel(1), channel(2), 1.0]
}

/// The sRGB bytes of a linear RGBA colour (alpha kept linear).
pub(crate) fn to_srgb8(c: [f32; 4]) -> image::Rgba<u8> {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    image::Rgba([
        byte(linear_to_srgb(c[0])),
        byte(linear_to_srgb(c[1])),
        byte(linear_to_srgb(c[2])),
        byte(c[3]),
    ])
}

fn decode(v: u8) -> f32 {
    srgb_to_linear(f32::from(v) / 255.0)
}

// The sRGB transfer function (IEC 61966-2-1) and its inverse.
fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_through_linear() {
        for v in [0u8, 1, 10, 100, 200, 255] {
            assert_eq!(to_srgb8(srgb(v, v, v))[0], v);
        }
    }

    #[test]
    fn viridis_ends_are_the_colormap_ends() {
        assert_eq!(viridis(-1.0), srgb(0x44, 0x01, 0x54));
        assert_eq!(viridis(2.0), srgb(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(f32::NAN), viridis(0.0));
    }

    #[test]
    fn strata_alternate() {
        assert_ne!(strata(0), strata(1));
        assert_eq!(strata(0), strata(2));
    }
}
