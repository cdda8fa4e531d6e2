//! A CPU renderer: one ray per pixel, cast against the scene's colliders through rapier's query
//! pipeline, Lambert-shaded with a fixed directional light plus ambient.
//!
//! The rays are answered by the broad phase's BVH, which rapier builds and refits during a
//! physics step. Two consequences, both handled here:
//! - A world that was built but never stepped has an empty BVH (every ray would miss).
//!   [`render`] detects an enabled collider without a BVH leaf and then renders a clone whose
//!   broad phase was brought up to date by one [`CollisionPipeline`] step (collision detection
//!   only: no time passes, nothing moves). That path allocates the clone; a stepped world renders
//!   with no allocation but the image buffer.
//! - A collider disabled since the last step (e.g. a withdrawn support) keeps its BVH leaf until
//!   the next step, and [`QueryFilter`] does not look at the enabled flag, so the ray cast uses a
//!   predicate that skips disabled colliders.
//!
//! Bodies moved by hand between steps (without stepping) are drawn where the last step left
//! their BVH leaves; render after stepping.

use rapier3d_f64::prelude::*;
use tendon_core::CoreError;

use crate::scene::{Handles, Part, World};

/// Largest accepted image width or height [pixels].
pub const MAX_IMAGE_SIZE: usize = 4096;

/// Colour of pixels whose ray hits nothing.
pub const BACKGROUND: [u8; 3] = [236, 238, 242];

/// Base colour of a collider not listed in [`Handles::parts`].
const UNKNOWN: [u8; 3] = [128, 128, 128];

/// Ambient and diffuse weights (their sum is 1: a face lit head-on shows its base colour).
const AMBIENT: f64 = 0.3;
const DIFFUSE: f64 = 0.7;

/// Direction towards the light (normalised at use): from the camera's side, above the palm.
const TOWARDS_LIGHT: Vector = Vector::new(0.35, 0.8, 0.5);

/// Longest ray [m]; the scene is ~0.2 m across.
const MAX_TOI_M: f64 = 100.0;

/// Base colour of a part: distinct hues, so that shading (a brightness scale) keeps them apart.
pub fn base_colour(part: Part) -> [u8; 3] {
    match part {
        Part::Palm => [150, 90, 200],     // purple
        Part::Finger => [70, 130, 220],   // blue
        Part::FingerTip => [225, 55, 55], // red
        Part::ThumbPad => [60, 185, 80],  // green
        Part::Object => [240, 200, 40],   // yellow
        Part::Support => [235, 135, 40],  // orange
    }
}

/// A pinhole camera in the palm (= rapier world) frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position [m].
    pub eye_m: [f64; 3],
    /// The point the camera looks at [m].
    pub target_m: [f64; 3],
    /// Up direction (need not be normalised or orthogonal to the view direction, but must not
    /// be parallel to it).
    pub up: [f64; 3],
    /// Vertical field of view [rad], in (0, π).
    pub vertical_fov_rad: f64,
}

impl Default for Camera {
    /// Looks at the pinch from the side (+y), a little from the fingertip side (+x) and from
    /// above (+z), so that the finger, the fingertip pad, the object, the thumb pad's top face
    /// and the support are all in view and the object is not hidden by the finger.
    fn default() -> Self {
        Self { eye_m: [0.09, 0.25, 0.0], target_m: [0.03, 0.0, -0.058], up: [0.0, 0.0, 1.0], vertical_fov_rad: 0.68 }
    }
}

/// The camera's orthonormal frame and the image-plane scale.
#[derive(Debug, Clone, Copy)]
struct Basis {
    eye: Vector,
    forward: Vector,
    right: Vector,
    up: Vector,
    /// tan(vertical_fov / 2).
    tan_half: f64,
}

impl Basis {
    /// Ray direction (unit) through the image point (`px`, `py`) [pixels from the top left].
    fn direction(&self, px: f64, py: f64, width: usize, height: usize) -> Vector {
        let (w, h) = (width as f64, height as f64);
        let aspect = w / h;
        let x = (2.0 * px / w - 1.0) * self.tan_half * aspect;
        let y = (1.0 - 2.0 * py / h) * self.tan_half;
        (self.forward + self.right * x + self.up * y).normalize()
    }
}

impl Camera {
    /// The camera frame, or `None` if the camera is degenerate (non-finite values, eye at the
    /// target, up parallel to the view direction, field of view outside (0, π)).
    fn basis(&self) -> Option<Basis> {
        let [eye, target, up] = [self.eye_m, self.target_m, self.up].map(|a| Vector::new(a[0], a[1], a[2]));
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return None;
        }
        if !(self.vertical_fov_rad.is_finite()
            && self.vertical_fov_rad > 0.0
            && self.vertical_fov_rad < std::f64::consts::PI)
        {
            return None;
        }
        let forward = (target - eye).try_normalize()?;
        let right = forward.cross(up).try_normalize()?;
        let up = right.cross(forward);
        Some(Basis { eye, forward, right, up, tan_half: (0.5 * self.vertical_fov_rad).tan() })
    }

    /// Where the world point `p_world` [m] appears in a `width`×`height` image: continuous pixel
    /// coordinates (x to the right, y down; pixel (i, j) covers [i, i+1)×[j, j+1), so its centre
    /// is (i + 0.5, j + 0.5)). `None` if the point is not in front of the camera, falls outside
    /// the image, the size is zero, or the camera is degenerate.
    pub fn project(&self, p_world: [f64; 3], width: usize, height: usize) -> Option<(f64, f64)> {
        if width == 0 || height == 0 {
            return None;
        }
        let b = self.basis()?;
        let d = Vector::new(p_world[0], p_world[1], p_world[2]) - b.eye;
        let depth = d.dot(b.forward);
        if !(depth.is_finite() && depth > 0.0) {
            return None;
        }
        let (w, h) = (width as f64, height as f64);
        let x = d.dot(b.right) / (depth * b.tan_half * (w / h));
        let y = d.dot(b.up) / (depth * b.tan_half);
        let px = 0.5 * (x + 1.0) * w;
        let py = 0.5 * (1.0 - y) * h;
        ((0.0..w).contains(&px) && (0.0..h).contains(&py)).then_some((px, py))
    }
}

/// An RGB image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width [pixels].
    pub width: usize,
    /// Height [pixels].
    pub height: usize,
    /// Row-major pixels, 3 bytes (r, g, b) each, row 0 at the top.
    pub rgb: Vec<u8>,
}

impl Image {
    /// The colour of pixel (`x`, `y`), `None` outside the image.
    pub fn pixel(&self, x: usize, y: usize) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let k = 3 * (y * self.width + x);
        Some([*self.rgb.get(k)?, *self.rgb.get(k + 1)?, *self.rgb.get(k + 2)?])
    }
}

/// Checks the render size an env is built with (`render_width`, `render_height`).
pub fn check_render_size(width: usize, height: usize) -> Result<(), CoreError> {
    check_size("render_width", width)?;
    check_size("render_height", height)
}

/// Checks an image side (1..=[`MAX_IMAGE_SIZE`] pixels), naming its `field`.
pub fn check_size(field: &str, value: usize) -> Result<(), CoreError> {
    if (1..=MAX_IMAGE_SIZE).contains(&value) {
        Ok(())
    } else {
        Err(CoreError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: format!("must be in 1..={MAX_IMAGE_SIZE} pixels"),
        })
    }
}

/// Whether every enabled collider has a leaf in the broad phase's BVH (false for a world that
/// was never stepped, or one with colliders added or re-enabled since its last step).
fn bvh_covers_enabled_colliders(world: &World) -> bool {
    let qp = world.broad_phase.as_query_pipeline(
        world.narrow_phase.query_dispatcher(),
        &world.bodies,
        &world.colliders,
        QueryFilter::default(),
    );
    world.colliders.iter().all(|(h, co)| !co.is_enabled() || qp.bvh.leaf_node(h.into_raw_parts().0).is_some())
}

/// Renders the scene seen by `camera` into a `width`×`height` image, one ray per pixel centre.
///
/// Disabled colliders (a withdrawn support) are not drawn. A never-stepped world is rendered
/// from a clone whose broad phase is brought up to date first (see the module docs).
///
/// # Errors
/// [`CoreError::InvalidParameter`] for a `width` or `height` outside 1..=[`MAX_IMAGE_SIZE`]
/// (field `width` / `height`) or a degenerate camera (field `camera`).
pub fn render(
    world: &World,
    handles: &Handles,
    camera: &Camera,
    width: usize,
    height: usize,
) -> Result<Image, CoreError> {
    check_size("width", width)?;
    check_size("height", height)?;
    let basis = camera.basis().ok_or_else(|| CoreError::InvalidParameter {
        field: "camera".into(),
        value: format!("{camera:?}"),
        reason:
            "needs finite values, eye != target, up not parallel to the view direction and 0 < vertical_fov_rad < π"
                .into(),
    })?;
    if bvh_covers_enabled_colliders(world) {
        Ok(trace(world, handles, &basis, width, height))
    } else {
        let mut w = world.clone();
        CollisionPipeline::new().step(
            w.params.prediction_distance(),
            &mut w.islands,
            &mut w.broad_phase,
            &mut w.narrow_phase,
            &mut w.bodies,
            &mut w.colliders,
            &(),
            &(),
        );
        Ok(trace(&w, handles, &basis, width, height))
    }
}

fn part_of(handles: &Handles, collider: ColliderHandle) -> Option<Part> {
    handles.parts.iter().find(|(h, _)| *h == collider).map(|(_, p)| *p)
}

/// Lambert shading of `base` for a surface with normal `normal` seen along `dir`.
fn shade(base: [u8; 3], normal: Vector, dir: Vector, towards_light: Vector) -> [u8; 3] {
    // Face the viewer (a ray never leaves a surface through its back).
    let n = if normal.dot(dir) > 0.0 { -normal } else { normal };
    let k = AMBIENT + DIFFUSE * n.dot(towards_light).max(0.0);
    base.map(|c| (f64::from(c) * k).round().clamp(0.0, 255.0) as u8)
}

fn trace(world: &World, handles: &Handles, basis: &Basis, width: usize, height: usize) -> Image {
    let enabled_only = |_: ColliderHandle, co: &Collider| co.is_enabled();
    let filter = QueryFilter::default().predicate(&enabled_only);
    let qp = world.broad_phase.as_query_pipeline(
        world.narrow_phase.query_dispatcher(),
        &world.bodies,
        &world.colliders,
        filter,
    );
    let towards_light = TOWARDS_LIGHT.normalize();
    let mut rgb = Vec::with_capacity(3 * width * height);
    for j in 0..height {
        for i in 0..width {
            let dir = basis.direction(i as f64 + 0.5, j as f64 + 0.5, width, height);
            let ray = Ray::new(basis.eye, dir);
            let colour = match qp.cast_ray_and_get_normal(&ray, MAX_TOI_M, true) {
                Some((h, hit)) => {
                    shade(part_of(handles, h).map_or(UNKNOWN, base_colour), hit.normal, dir, towards_light)
                }
                None => BACKGROUND,
            };
            rgb.extend_from_slice(&colour);
        }
    }
    Image { width, height, rgb }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::params::{SceneParams, TimingParams};
    use tendon_core::FingerGeometry;

    const PARTS: [Part; 6] = [Part::Palm, Part::Finger, Part::FingerTip, Part::ThumbPad, Part::Object, Part::Support];
    const W: usize = 256;
    const H: usize = 256;

    fn built() -> (World, Handles) {
        crate::scene::build(&SceneParams::default(), &FingerGeometry::default(), &TimingParams::default()).unwrap()
    }

    fn stepped() -> (World, Handles) {
        let (mut world, handles) = built();
        world.step(&mut PhysicsPipeline::new());
        (world, handles)
    }

    fn hue(c: [u8; 3]) -> f64 {
        let [r, g, b] = c.map(f64::from);
        let (max, min) = (r.max(g).max(b), r.min(g).min(b));
        if max - min < 1e-9 {
            return 0.0;
        }
        let h = if max == r {
            (g - b) / (max - min)
        } else if max == g {
            2.0 + (b - r) / (max - min)
        } else {
            4.0 + (r - g) / (max - min)
        };
        (h * 60.0).rem_euclid(360.0)
    }

    /// The part whose base hue is nearest the pixel's, `None` for the background.
    fn class(c: [u8; 3]) -> Option<Part> {
        if c == BACKGROUND {
            return None;
        }
        let d = |a: f64, b: f64| {
            let x = (a - b).rem_euclid(360.0);
            x.min(360.0 - x)
        };
        PARTS.into_iter().min_by(|a, b| d(hue(base_colour(*a)), hue(c)).total_cmp(&d(hue(base_colour(*b)), hue(c))))
    }

    fn class_at(img: &Image, cam: &Camera, p: Vector) -> Option<Part> {
        let (x, y) = cam.project([p.x, p.y, p.z], img.width, img.height).expect("point in view");
        class(img.pixel(x as usize, y as usize).unwrap())
    }

    fn centre(world: &World, h: ColliderHandle) -> Vector {
        world.colliders.get(h).unwrap().position().translation
    }

    #[test]
    fn render_base_colours_are_distinct_hue_classes() {
        for p in PARTS {
            assert_eq!(class(base_colour(p)), Some(p));
        }
    }

    #[test]
    fn render_shows_object_fingertip_and_thumb_pad_where_projected() {
        let (world, handles) = stepped();
        let cam = Camera::default();
        let img = render(&world, &handles, &cam, W, H).unwrap();
        assert_eq!(img.rgb.len(), 3 * W * H);
        let object = centre(&world, handles.object_collider);
        let tip = centre(&world, handles.tip_collider);
        assert!((tip - Vector::new(0.047, 0.0, -0.073)).length() < 0.01, "tip at {tip:?}");
        assert_eq!(class_at(&img, &cam, object), Some(Part::Object));
        assert_eq!(class_at(&img, &cam, tip), Some(Part::FingerTip));
        // A point on the thumb pad's top face, beside the object on the camera's side.
        let pad_top = Vector::new(0.062, 0.010, -0.112);
        assert_eq!(class_at(&img, &cam, pad_top), Some(Part::ThumbPad));
        // The finger's middle phalanx and the palm are in view too.
        let all: Vec<Part> = img.rgb.chunks(3).filter_map(|c| class([c[0], c[1], c[2]])).collect();
        for p in PARTS {
            assert!(all.contains(&p), "{p:?} not visible");
        }
    }

    #[test]
    fn render_never_stepped_world_matches_stepped_world() {
        let (world, handles) = built();
        let cam = Camera::default();
        let fresh = render(&world, &handles, &cam, 64, 64).unwrap();
        let (world2, handles2) = stepped();
        let after = render(&world2, &handles2, &cam, 64, 64).unwrap();
        // One step moves the finger by micrometres: shading may change by a level, classes not.
        let differing = fresh
            .rgb
            .chunks(3)
            .zip(after.rgb.chunks(3))
            .filter(|(a, b)| class([a[0], a[1], a[2]]) != class([b[0], b[1], b[2]]))
            .count();
        assert!(differing <= 2, "{differing} pixels changed class");
        assert_eq!(class_at(&fresh, &cam, centre(&world2, handles2.object_collider)), Some(Part::Object));
        assert_eq!(class_at(&fresh, &cam, centre(&world2, handles2.tip_collider)), Some(Part::FingerTip));
    }

    #[test]
    fn render_bvh_exists_only_after_a_step() {
        let (mut world, _) = built();
        assert!(
            !bvh_covers_enabled_colliders(&world),
            "a fresh world already has a BVH: the clone fallback is dead code"
        );
        world.step(&mut PhysicsPipeline::new());
        assert!(bvh_covers_enabled_colliders(&world));
    }

    #[test]
    fn render_sphere_object_is_visible() {
        let mut scene = SceneParams::default();
        scene.object.shape = crate::params::ObjectShape::Sphere;
        let (mut world, handles) =
            crate::scene::build(&scene, &FingerGeometry::default(), &TimingParams::default()).unwrap();
        world.step(&mut PhysicsPipeline::new());
        let cam = Camera::default();
        let img = render(&world, &handles, &cam, W, H).unwrap();
        assert_eq!(class_at(&img, &cam, centre(&world, handles.object_collider)), Some(Part::Object));
        assert_eq!(class_at(&img, &cam, centre(&world, handles.tip_collider)), Some(Part::FingerTip));
    }

    #[test]
    fn render_capsule_object_on_a_tilted_pad_is_visible() {
        let mut scene = SceneParams::default();
        scene.object.shape = crate::params::ObjectShape::Capsule;
        scene.object.yaw_rad = 0.3;
        scene.thumb_pad_tilt_rad = [0.1, -0.1];
        let (mut world, handles) =
            crate::scene::build(&scene, &FingerGeometry::default(), &TimingParams::default()).unwrap();
        world.step(&mut PhysicsPipeline::new());
        let cam = Camera::default();
        let img = render(&world, &handles, &cam, W, H).unwrap();
        let object = centre(&world, handles.object_collider);
        assert_eq!(class_at(&img, &cam, object), Some(Part::Object));
        // The capsule's long axis (local x, 4·size_m end to end): its caps are drawn too.
        let cap = object
            + world.colliders.get(handles.object_collider).unwrap().position().rotation * Vector::new(0.018, 0.0, 0.0);
        assert_eq!(class_at(&img, &cam, cap), Some(Part::Object));
        assert_eq!(class_at(&img, &cam, centre(&world, handles.tip_collider)), Some(Part::FingerTip));
    }

    #[test]
    fn render_miss_gives_background() {
        let (world, handles) = stepped();
        // Looking away from the scene.
        let cam =
            Camera { eye_m: [0.0, 0.3, 0.0], target_m: [0.0, 1.0, 0.0], up: [0.0, 0.0, 1.0], vertical_fov_rad: 0.7 };
        let img = render(&world, &handles, &cam, 16, 8).unwrap();
        assert!(img.rgb.chunks(3).all(|c| c == BACKGROUND));
        // The default view's top-left corner is empty too (above the palm, behind the MCP).
        let img = render(&world, &handles, &Camera::default(), 32, 32).unwrap();
        assert_eq!(img.pixel(0, 0), Some(BACKGROUND));
    }

    #[test]
    fn render_rejects_bad_sizes_and_cameras() {
        let (world, handles) = stepped();
        let cam = Camera::default();
        for (w, h, field) in [(0, 0, "width"), (5000, 10, "width"), (10, 0, "height"), (10, 5000, "height")] {
            match render(&world, &handles, &cam, w, h) {
                Err(CoreError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{w}x{h}: {other:?}"),
            }
        }
        assert!(render(&world, &handles, &cam, 1, 1).is_ok());
        let bad = Camera {
            up: [0.0, -1.0, 0.0],
            target_m: [0.09, 0.0, 0.0],
            eye_m: [0.09, 0.25, 0.0],
            vertical_fov_rad: 0.7,
        };
        assert!(
            matches!(render(&world, &handles, &bad, 8, 8), Err(CoreError::InvalidParameter { ref field, .. }) if field == "camera")
        );
        assert_eq!(bad.project([0.0; 3], 8, 8), None);
        assert_eq!(cam.project([0.0; 3], 0, 8), None);
        // Behind the camera.
        assert_eq!(cam.project([0.2, 1.0, 0.1], 8, 8), None);
    }

    #[test]
    fn render_project_is_consistent_with_rays() {
        let cam = Camera::default();
        let b = cam.basis().unwrap();
        let (w, h) = (40, 30);
        let (px, py) = (12.5, 20.5);
        let p = b.eye + b.direction(px, py, w, h) * 0.2;
        let (x, y) = cam.project([p.x, p.y, p.z], w, h).unwrap();
        assert!((x - px).abs() < 1e-9 && (y - py).abs() < 1e-9, "{x} {y}");
        let t = cam.target_m;
        let (x, y) = cam.project(t, w, h).unwrap();
        assert!((x - 20.0).abs() < 1e-9 && (y - 15.0).abs() < 1e-9);
    }

    #[test]
    fn render_disabled_support_is_not_drawn() {
        let (mut world, handles) = stepped();
        let cam = Camera::default();
        // A point on the support's +y face, beside the object, not covered by the finger.
        let on_support = Vector::new(0.062, -0.012, -0.086);
        let img = render(&world, &handles, &cam, W, H).unwrap();
        assert_eq!(class_at(&img, &cam, on_support), Some(Part::Support));
        // Disabled but not stepped: its BVH leaf is still there; the predicate must skip it.
        world.colliders.get_mut(handles.support_collider).unwrap().set_enabled(false);
        let img = render(&world, &handles, &cam, W, H).unwrap();
        let seen = img.rgb.chunks(3).filter(|c| class([c[0], c[1], c[2]]) == Some(Part::Support)).count();
        assert_eq!(seen, 0);
        // And after a step (leaf removed).
        world.step(&mut PhysicsPipeline::new());
        let img = render(&world, &handles, &cam, W, H).unwrap();
        let seen = img.rgb.chunks(3).filter(|c| class([c[0], c[1], c[2]]) == Some(Part::Support)).count();
        assert_eq!(seen, 0);
    }

    /// Writes the default view to `$TENDON_RENDER_PPM` (a manual check; skipped otherwise).
    #[test]
    fn render_dump_ppm_if_requested() {
        let Ok(path) = std::env::var("TENDON_RENDER_PPM") else { return };
        let (world, handles) = stepped();
        let img = render(&world, &handles, &Camera::default(), 512, 512).unwrap();
        let mut bytes = format!("P6\n{} {}\n255\n", img.width, img.height).into_bytes();
        bytes.extend_from_slice(&img.rgb);
        std::fs::write(path, bytes).unwrap();
    }
}
