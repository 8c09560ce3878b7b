//! What the golden-image tests share: the pinned CPU adapters and the comparison with a
//! committed reference image (`TALUS_BLESS=1` rewrites it from Vulkan's).

use std::path::{Path, PathBuf};

use talus_render::{Backend, Label, RenderError, Renderer, RendererOptions, ScaleBar};

/// Largest channel difference (of 255) for two pixels to count as equal.
const PIXEL_TOLERANCE: u8 = 8;
/// Largest fraction of pixels allowed to differ by more than the tolerance.
const MAX_DIFFERING: f64 = 0.01;

/// Pinned backend and CPU adapter: the reference pixels must not depend on the machine's GPU.
pub fn lavapipe() -> Renderer {
    Renderer::with_options(&RendererOptions {
        backend: Some(Backend::Vulkan),
        fallback_only: true,
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The committed reference `name` (`tests/golden/<name>.png`).
fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.png"))
}

/// Whether the references are being rewritten (`TALUS_BLESS=1`).
fn blessing() -> bool {
    std::env::var_os("TALUS_BLESS").is_some_and(|v| v == "1")
}

/// Checks that `img`, rendered by `renderer` (pinned [`lavapipe`]), matches the reference
/// `name` as [`assert_near_reference`] does; with `TALUS_BLESS=1`, writes it as the reference
/// instead.
pub fn assert_matches_reference(renderer: &Renderer, img: &image::RgbaImage, name: &str) {
    if blessing() {
        let png = talus_render::encode_png(img).expect("encode");
        std::fs::write(reference(name), png).expect("write reference");
        return;
    }
    assert_near_reference(renderer, img, name);
}

/// Checks that `img`, rendered by `renderer`, matches the reference `name` but for at most
/// 1 % of its pixels; never rewrites it (and, while it is rewritten, does not compare).
pub fn assert_near_reference(renderer: &Renderer, img: &image::RgbaImage, name: &str) {
    if blessing() {
        return;
    }
    let path = reference(name);
    let bless = "regenerate it with TALUS_BLESS=1 cargo test -p talus-render --test 'golden_*'";
    let expected = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; {bless}", path.display()))
        .into_rgba8();
    assert_eq!(img.dimensions(), expected.dimensions());
    let differing = img
        .pixels()
        .zip(expected.pixels())
        .filter(|(a, b)| {
            a.0.iter()
                .zip(b.0)
                .any(|(&x, y)| x.abs_diff(y) > PIXEL_TOLERANCE)
        })
        .count();
    let fraction = differing as f64 / f64::from(img.width() * img.height());
    if fraction > MAX_DIFFERING {
        let actual = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.actual.png"));
        let png = talus_render::encode_png(img).expect("encode");
        std::fs::write(&actual, png).expect("write actual image");
        panic!(
            "{:.2} % of pixels differ from {} (allowed {:.2} %) on {}; actual image: {}",
            100.0 * fraction,
            path.display(),
            100.0 * MAX_DIFFERING,
            renderer.adapter_info(),
            actual.display()
        );
    }
}

/// The scenes' time stamp, in the top-left corner.
pub fn time_stamp() -> Label {
    Label {
        text: "t = 1.00 s".into(),
        x: 4.0,
        y: 4.0,
        size: 14.0,
        color: [0.0, 0.0, 0.0, 1.0],
    }
}

/// The scenes' scale bar.
pub fn scale_bar() -> ScaleBar {
    ScaleBar {
        length: 2.0,
        label: "2 mm".into(),
    }
}

/// The renderer on wgpu's GL backend, on a CPU adapter (Mesa's llvmpipe, from `libegl1
/// libgl1-mesa-dri`, which `scripts/setup` installs); `None`, said on stderr, only where the
/// machine offers no GL adapter.
pub fn gl() -> Option<Renderer> {
    let options = RendererOptions {
        backend: Some(Backend::Gl),
        fallback_only: true,
    };
    match Renderer::with_options(&options) {
        Ok(renderer) => Some(renderer),
        Err(RenderError::NoAdapter(why)) => {
            eprintln!("skipped: this machine offers no GL adapter ({why})");
            None
        }
        Err(e) => panic!("{e}"),
    }
}
