//! Camera maths: view and projection matrices, pixel footprint, the cut-away half-space.

// wgpu's clip space is the DirectX one: y up, depth in [0, 1].
use glam::camera::rh::proj::directx::{orthographic, perspective};
use glam::camera::rh::view::{look_at_mat4, look_to_mat4};
use glam::{Mat4, Vec3};

use crate::{Camera, RenderError};

/// The parts of a camera that do not depend on what is drawn.
pub(crate) struct Eye {
    /// World to view space (right-handed, looking down -z).
    pub view: Mat4,
    /// Orthographic projection (2D and cut-away) rather than perspective.
    pub ortho: bool,
    /// Pixel footprint in world units at view depth `s`: `px.0 + px.1 * s`.
    pub px: (f32, f32),
    /// World units per pixel where the scale bar applies (the target's distance in perspective).
    pub scale_bar_px: f32,
    /// Cut-away plane `(origin, normal)`: primitives on its positive side are dropped.
    pub cut: Option<(Vec3, Vec3)>,
    /// Orthographic half width in world units (0 in perspective).
    half_width: f32,
    /// Perspective aspect ratio and vertical field of view in radians (0 when orthographic).
    aspect: f32,
    fov_y: f32,
    /// A length typical of the view (half width, or eye-target distance) to size margins.
    reach: f32,
}

impl Eye {
    /// Checks the camera and builds its view of a `width` x `height` image.
    pub fn new(camera: &Camera, width: u32, height: u32) -> Result<Eye, RenderError> {
        let aspect = width as f32 / height as f32;
        let invalid = |what: &str| Err(RenderError::InvalidFrame(format!("camera: {what}")));
        match *camera {
            Camera::Ortho2d { center, half_width } => {
                if !positive(half_width) {
                    return invalid("half_width must be positive");
                }
                let view = Mat4::from_translation(Vec3::new(-center[0], -center[1], 0.0));
                Ok(Eye::orthographic(view, half_width, width, None))
            }
            Camera::CutAway {
                origin,
                normal,
                up,
                half_width,
            } => {
                let (origin, normal, up) = (Vec3::from(origin), Vec3::from(normal), Vec3::from(up));
                if !positive(half_width) {
                    return invalid("half_width must be positive");
                }
                let Some(normal) = normal.try_normalize() else {
                    return invalid("cut-away normal is zero");
                };
                if normal.cross(up).length_squared() <= 1e-12 * up.length_squared() {
                    return invalid("cut-away up is parallel to the normal");
                }
                // Looking along -normal from the plane itself: view z is (p - origin)·normal.
                let view = look_to_mat4(origin, -normal, up);
                Ok(Eye::orthographic(
                    view,
                    half_width,
                    width,
                    Some((origin, normal)),
                ))
            }
            Camera::Perspective {
                eye,
                target,
                fov_y_deg,
            } => {
                let (eye, target) = (Vec3::from(eye), Vec3::from(target));
                if !positive(fov_y_deg) || fov_y_deg >= 180.0 {
                    return invalid("fov_y_deg must lie in (0, 180)");
                }
                let Some(forward) = (target - eye).try_normalize() else {
                    return invalid("eye and target coincide");
                };
                // z up, unless looking straight up or down.
                let up = if forward.cross(Vec3::Z).length_squared() > 1e-8 {
                    Vec3::Z
                } else {
                    Vec3::Y
                };
                let fov_y = fov_y_deg.to_radians();
                let px_per_depth = 2.0 * (0.5 * fov_y).tan() / height as f32;
                let reach = eye.distance(target);
                Ok(Eye {
                    view: look_at_mat4(eye, target, up),
                    ortho: false,
                    px: (0.0, px_per_depth),
                    scale_bar_px: px_per_depth * reach,
                    cut: None,
                    half_width: 0.0,
                    aspect,
                    fov_y,
                    reach,
                })
            }
        }
    }

    fn orthographic(view: Mat4, half_width: f32, width: u32, cut: Option<(Vec3, Vec3)>) -> Eye {
        let px = 2.0 * half_width / width as f32;
        Eye {
            view,
            ortho: true,
            px: (px, 0.0),
            scale_bar_px: px,
            cut,
            half_width,
            aspect: 0.0,
            fov_y: 0.0,
            reach: half_width,
        }
    }

    /// Whether a point survives the cut-away.
    pub fn keeps(&self, p: [f32; 3]) -> bool {
        self.cut
            .is_none_or(|(origin, normal)| (Vec3::from(p) - origin).dot(normal) <= 0.0)
    }

    /// View depth (distance in front of the camera along its axis) of a world point.
    pub fn depth(&self, p: [f32; 3]) -> f32 {
        -self.view.transform_point3(Vec3::from(p)).z
    }

    /// Projection enclosing the view depths `[near, far]` of what is drawn (`None`: nothing).
    pub fn projection(&self, depths: Option<(f32, f32)>, height: u32) -> Mat4 {
        let (lo, hi) = depths.unwrap_or((0.0, self.reach));
        // Padding keeps primitives lying exactly on the bounds (flat 2D scenes) inside.
        let pad = 0.05 * (hi - lo) + 0.01 * self.reach;
        if self.ortho {
            let half_height = self.px.0 * height as f32 * 0.5;
            orthographic(
                -self.half_width,
                self.half_width,
                -half_height,
                half_height,
                lo - pad,
                hi + pad,
            )
        } else {
            let far = if hi > 0.0 {
                hi + pad
            } else {
                100.0 * self.reach
            };
            // A near plane far from the eye keeps depth precision; never behind the eye.
            let near = (lo - pad).max(far * 1e-4);
            perspective(self.fov_y, self.aspect, near, far)
        }
    }
}

/// Finite and above zero (NaN is neither).
fn positive(v: f32) -> bool {
    v.is_finite() && v > 0.0
}
