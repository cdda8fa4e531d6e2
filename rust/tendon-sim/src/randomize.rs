//! Seeded per-episode randomisation: one ChaCha8 stream per reset seed, no global RNG.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tendon_core::CoreError;

use crate::params::{invalid, ObjectParams, ObjectShape, SceneParams, SimParams};

/// A closed range [lo, hi]; lo = hi fixes the value.
pub type Range = [f64; 2];

/// Ranges sampled at every reset. `Default` = no randomisation (every range at its nominal).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RandomizationParams {
    /// Shapes drawn uniformly; empty keeps the configured one.
    pub object_shapes: Vec<ObjectShape>,
    /// Object size (radius / half-extent) [m]; `None` keeps the configured value.
    pub object_size_m: Option<Range>,
    /// Object mass [kg].
    pub object_mass_kg: Option<Range>,
    /// Object friction coefficient [1].
    pub object_friction: Option<Range>,
    /// Offset of the object's start position on the pad, each of x and y [m].
    pub object_offset_m: Option<Range>,
    /// Scale of the tendon stiffness k₀ (and k₁) [1].
    pub tendon_stiffness_scale: Option<Range>,
    /// Pretension f₀ [N].
    pub pretension_n: Option<Range>,
    /// Common scale of the routing radii R₁…R₅ [1].
    pub routing_radii_scale: Option<Range>,
    /// Object start rotation about the pad normal [rad] (absolute; `None` keeps the configured
    /// `scene.object.yaw_rad`). Drawn by [`Self::sample_conditions`].
    pub object_yaw_rad: Option<Range>,
    /// Offset of the thumb pad's top-face centre from `scene.thumb_pad_top_m`, each of x, y and z
    /// [m]. Drawn by [`Self::sample_conditions`].
    pub thumb_pad_offset_m: Option<Range>,
    /// Thumb pad tilt, each of the two (about palm x, then palm y) [rad] (absolute; `None` keeps
    /// `scene.thumb_pad_tilt_rad`); within (−π/2, π/2). Drawn by [`Self::sample_conditions`].
    pub thumb_pad_tilt_rad: Option<Range>,
    /// Thumb pad friction coefficient [1] (absolute, > 0). Drawn by [`Self::sample_conditions`].
    pub thumb_pad_friction: Option<Range>,
    /// Plant-only scale of each routing radius R₁…R₅, drawn independently [1] (> 0); the
    /// controller keeps its nominal R. Drawn by [`Self::sample_conditions`].
    pub plant_routing_radii_scale: Option<Range>,
    /// Plant-only scale of the tendon spring k₀ and k₁ [1] (> 0). Drawn by
    /// [`Self::sample_conditions`].
    pub plant_tendon_stiffness_scale: Option<Range>,
    /// Plant-only scale of the tendons' initial pretension [1] (> 0). Drawn by
    /// [`Self::sample_conditions`].
    pub plant_pretension_scale: Option<Range>,
}

/// Stream numbers of [`RandomizationParams::sample_conditions`]: one ChaCha8 stream of the
/// episode seed per condition, so that enabling one never shifts another's draws (stream 0 is
/// the one [`RandomizationParams::sample`] hands to `sample_with`).
pub mod streams {
    /// Object yaw.
    pub const OBJECT_YAW: u64 = 1;
    /// Thumb pad offset (x, y, z in that order).
    pub const PAD_OFFSET: u64 = 2;
    /// Thumb pad tilts (about x, then y).
    pub const PAD_TILT: u64 = 3;
    /// Thumb pad friction.
    pub const PAD_FRICTION: u64 = 4;
    /// Plant routing radii R₁…R₅ (in that order).
    pub const PLANT_ROUTING: u64 = 5;
    /// Plant tendon stiffness.
    pub const PLANT_STIFFNESS: u64 = 6;
    /// Plant pretension.
    pub const PLANT_PRETENSION: u64 = 7;
}

/// Pose and friction of the thumb pad in one episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PadPose {
    /// Offset of the pad's top-face centre, added to `scene.thumb_pad_top_m` [m].
    pub offset_m: [f64; 3],
    /// Tilt about palm x, then about palm y, about the top-face centre [rad]; replaces
    /// `scene.thumb_pad_tilt_rad`.
    pub tilt_rad: [f64; 2],
    /// Friction coefficient [1]; replaces `scene.thumb_pad_friction`.
    pub friction: f64,
}

impl Default for PadPose {
    /// The default scene's pad: no offset, no tilt, its friction (what an episode JSON without
    /// `thumb_pad` gets).
    fn default() -> Self {
        let scene = SceneParams::default();
        Self { offset_m: [0.0; 3], tilt_rad: scene.thumb_pad_tilt_rad, friction: scene.thumb_pad_friction }
    }
}

impl PadPose {
    /// The configured pad of `scene`: no offset, its tilt and friction.
    pub fn nominal(scene: &SceneParams) -> Self {
        Self { offset_m: [0.0; 3], tilt_rad: scene.thumb_pad_tilt_rad, friction: scene.thumb_pad_friction }
    }
}

/// Model error of the plant alone: the controller keeps its nominal model, as on hardware whose
/// routing, springs and pretension differ from their data-sheet values. `Default` = no error
/// (every scale 1, which leaves the plant bit-identical to the controller's model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantError {
    /// Scale of each of the plant's routing radii R₁…R₅ [1] (> 0). A custom routing matrix has
    /// no radii: each of its entries is scaled by the mean of the five.
    pub routing_radii_scale: [f64; 5],
    /// Scale of the plant's tendon spring k₀ and k₁ [1] (> 0).
    pub tendon_stiffness_scale: f64,
    /// Scale of the plant's initial tendon pretension [1] (> 0): its tendons start at
    /// f₀·scale along the positive null vector of its own Rᵀ (so the start posture stays
    /// torque-free in the plant), while the controller keeps f₀.
    pub pretension_scale: f64,
}

impl Default for PlantError {
    fn default() -> Self {
        Self { routing_radii_scale: [1.0; 5], tendon_stiffness_scale: 1.0, pretension_scale: 1.0 }
    }
}

impl PlantError {
    /// Checks that every scale is finite and > 0 (fields `episode.plant_error.*`).
    pub fn validate(&self) -> Result<(), CoreError> {
        for (i, v) in self.routing_radii_scale.iter().enumerate() {
            check_scale(&format!("episode.plant_error.routing_radii_scale[{i}]"), *v)?;
        }
        check_scale("episode.plant_error.tendon_stiffness_scale", self.tendon_stiffness_scale)?;
        check_scale("episode.plant_error.pretension_scale", self.pretension_scale)
    }

    /// The plant's parameters: `params` (the controller's) with this error applied to the
    /// routing radii (or custom matrix), the spring and the pretension f₀.
    pub fn apply(&self, params: &SimParams) -> SimParams {
        let mut p = params.clone();
        p.core.actuation.spring.stiffness_n_per_m *= self.tendon_stiffness_scale;
        p.core.actuation.spring.progressive_n_per_m2 *= self.tendon_stiffness_scale;
        p.core.tension.pretension_n *= self.pretension_scale;
        let r = &mut p.core.routing.radii;
        for (v, k) in
            [&mut r.r1_m, &mut r.r2_m, &mut r.r3_m, &mut r.r4_m, &mut r.r5_m].into_iter().zip(self.routing_radii_scale)
        {
            *v *= k;
        }
        let mean = self.routing_radii_scale.iter().sum::<f64>() / 5.0;
        for row in &mut p.core.routing.custom_matrix_m {
            for v in row {
                *v *= mean;
            }
        }
        p
    }
}

fn check_scale(field: &str, v: f64) -> Result<(), CoreError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and > 0"))
    }
}

/// What was drawn for one episode (also settable directly).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeConfig {
    /// Object.
    pub object: ObjectParams,
    /// Tendon stiffness scale [1].
    pub tendon_stiffness_scale: f64,
    /// Pretension [N].
    pub pretension_n: f64,
    /// Routing radii scale [1].
    pub routing_radii_scale: f64,
    /// Thumb pad pose and friction (missing in JSON: the default scene's pad).
    #[serde(default)]
    pub thumb_pad: PadPose,
    /// Model error of the plant alone (missing in JSON: none).
    #[serde(default)]
    pub plant_error: PlantError,
}

impl EpisodeConfig {
    /// The nominal episode of `params`.
    pub fn nominal(params: &SimParams) -> Self {
        Self {
            object: params.scene.object,
            tendon_stiffness_scale: 1.0,
            pretension_n: params.core.tension.pretension_n,
            routing_radii_scale: 1.0,
            thumb_pad: PadPose::nominal(&params.scene),
            plant_error: PlantError::default(),
        }
    }

    /// `params` with this episode applied (validated by the caller): the controller's and the
    /// scene's parameters; the plant's are `self.plant_error.apply` of these.
    pub fn apply(&self, params: &SimParams) -> SimParams {
        let mut p = params.clone();
        p.scene.object = self.object;
        for (top, d) in p.scene.thumb_pad_top_m.iter_mut().zip(self.thumb_pad.offset_m) {
            *top += d;
        }
        p.scene.thumb_pad_tilt_rad = self.thumb_pad.tilt_rad;
        p.scene.thumb_pad_friction = self.thumb_pad.friction;
        p.core.actuation.spring.stiffness_n_per_m *= self.tendon_stiffness_scale;
        p.core.actuation.spring.progressive_n_per_m2 *= self.tendon_stiffness_scale;
        p.core.tension.pretension_n = self.pretension_n;
        let r = &mut p.core.routing.radii;
        for v in [&mut r.r1_m, &mut r.r2_m, &mut r.r3_m, &mut r.r4_m, &mut r.r5_m] {
            *v *= self.routing_radii_scale;
        }
        for row in &mut p.core.routing.custom_matrix_m {
            for v in row {
                *v *= self.routing_radii_scale;
            }
        }
        p
    }
}

/// A uniform draw from [lo, hi] (lo when the range is a point).
pub fn draw_range(rng: &mut impl Rng, [lo, hi]: Range) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

fn check_range(field: &str, r: &Option<Range>) -> Result<(), CoreError> {
    if let Some([lo, hi]) = r {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(invalid(field, *lo, "range must be finite with lo ≤ hi"));
        }
    }
    Ok(())
}

/// A range of a positive quantity (a scale, a friction coefficient): also lo > 0.
fn check_positive_range(field: &str, r: &Option<Range>) -> Result<(), CoreError> {
    check_range(field, r)?;
    match r {
        Some([lo, _]) if *lo <= 0.0 => Err(invalid(field, *lo, "range must lie above 0")),
        _ => Ok(()),
    }
}

/// A ChaCha8 stream `stream` of the episode `seed`.
fn condition_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

impl RandomizationParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), CoreError> {
        check_range("randomization.object_size_m", &self.object_size_m)?;
        check_range("randomization.object_mass_kg", &self.object_mass_kg)?;
        check_range("randomization.object_friction", &self.object_friction)?;
        check_range("randomization.object_offset_m", &self.object_offset_m)?;
        check_range("randomization.tendon_stiffness_scale", &self.tendon_stiffness_scale)?;
        check_range("randomization.pretension_n", &self.pretension_n)?;
        check_range("randomization.routing_radii_scale", &self.routing_radii_scale)?;
        check_range("randomization.object_yaw_rad", &self.object_yaw_rad)?;
        check_range("randomization.thumb_pad_offset_m", &self.thumb_pad_offset_m)?;
        check_range("randomization.thumb_pad_tilt_rad", &self.thumb_pad_tilt_rad)?;
        if let Some(r) = self.thumb_pad_tilt_rad {
            if let Some(v) = r.into_iter().find(|v| v.abs() >= std::f64::consts::FRAC_PI_2) {
                return Err(invalid("randomization.thumb_pad_tilt_rad", v, "range must lie within (−π/2, π/2)"));
            }
        }
        check_positive_range("randomization.thumb_pad_friction", &self.thumb_pad_friction)?;
        check_positive_range("randomization.plant_routing_radii_scale", &self.plant_routing_radii_scale)?;
        check_positive_range("randomization.plant_tendon_stiffness_scale", &self.plant_tendon_stiffness_scale)?;
        check_positive_range("randomization.plant_pretension_scale", &self.plant_pretension_scale)
    }

    /// Draws an episode from `seed` (the same seed always gives the same episode):
    /// [`Self::sample_with`] on stream 0 of the seed, then [`Self::sample_conditions`].
    pub fn sample(&self, params: &SimParams, seed: u64) -> EpisodeConfig {
        let mut cfg = self.sample_with(params, &mut ChaCha8Rng::seed_from_u64(seed));
        self.sample_conditions(&mut cfg, seed);
        cfg
    }

    /// Draws the benchmark conditions — object yaw, thumb pad pose and friction, plant model
    /// error — into `cfg` from `seed`, each from its own ChaCha8 stream of the seed (see
    /// [`streams`]): enabling one never changes another's draws nor those of
    /// [`Self::sample_with`] (which this does not touch). A condition without a range keeps
    /// its value in `cfg`.
    pub fn sample_conditions(&self, cfg: &mut EpisodeConfig, seed: u64) {
        if let Some(r) = self.object_yaw_rad {
            cfg.object.yaw_rad = draw_range(&mut condition_rng(seed, streams::OBJECT_YAW), r);
        }
        if let Some(r) = self.thumb_pad_offset_m {
            let mut rng = condition_rng(seed, streams::PAD_OFFSET);
            cfg.thumb_pad.offset_m = std::array::from_fn(|_| draw_range(&mut rng, r));
        }
        if let Some(r) = self.thumb_pad_tilt_rad {
            let mut rng = condition_rng(seed, streams::PAD_TILT);
            cfg.thumb_pad.tilt_rad = std::array::from_fn(|_| draw_range(&mut rng, r));
        }
        if let Some(r) = self.thumb_pad_friction {
            cfg.thumb_pad.friction = draw_range(&mut condition_rng(seed, streams::PAD_FRICTION), r);
        }
        let e = &mut cfg.plant_error;
        if let Some(r) = self.plant_routing_radii_scale {
            let mut rng = condition_rng(seed, streams::PLANT_ROUTING);
            e.routing_radii_scale = std::array::from_fn(|_| draw_range(&mut rng, r));
        }
        if let Some(r) = self.plant_tendon_stiffness_scale {
            e.tendon_stiffness_scale = draw_range(&mut condition_rng(seed, streams::PLANT_STIFFNESS), r);
        }
        if let Some(r) = self.plant_pretension_scale {
            e.pretension_scale = draw_range(&mut condition_rng(seed, streams::PLANT_PRETENSION), r);
        }
    }

    /// Draws an episode from `rng` (a task draws its own values from the same stream after).
    pub fn sample_with(&self, params: &SimParams, rng: &mut impl Rng) -> EpisodeConfig {
        let mut draw = |r: &Option<Range>, nominal: f64| r.map_or(nominal, |r| draw_range(rng, r));
        let mut cfg = EpisodeConfig::nominal(params);
        let o = &mut cfg.object;
        o.size_m = draw(&self.object_size_m, o.size_m);
        o.mass_kg = draw(&self.object_mass_kg, o.mass_kg);
        o.friction = draw(&self.object_friction, o.friction);
        o.offset_m = [draw(&self.object_offset_m, o.offset_m[0]), draw(&self.object_offset_m, o.offset_m[1])];
        cfg.tendon_stiffness_scale = draw(&self.tendon_stiffness_scale, 1.0);
        cfg.pretension_n = draw(&self.pretension_n, cfg.pretension_n);
        cfg.routing_radii_scale = draw(&self.routing_radii_scale, 1.0);
        if !self.object_shapes.is_empty() {
            let k = rng.random_range(0..self.object_shapes.len());
            cfg.object.shape = self.object_shapes[k];
        }
        cfg
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    /// The pre-existing ranges only.
    fn old_ranges() -> RandomizationParams {
        RandomizationParams {
            object_shapes: vec![ObjectShape::Box, ObjectShape::Cylinder, ObjectShape::Sphere],
            object_size_m: Some([0.009, 0.014]),
            object_mass_kg: Some([0.01, 0.05]),
            object_friction: Some([0.6, 1.0]),
            object_offset_m: Some([-0.003, 0.003]),
            tendon_stiffness_scale: Some([0.8, 1.2]),
            pretension_n: Some([20.0, 30.0]),
            routing_radii_scale: Some([0.95, 1.05]),
            ..Default::default()
        }
    }

    /// Every condition on as well.
    fn all_ranges() -> RandomizationParams {
        RandomizationParams {
            object_yaw_rad: Some([-0.5, 0.5]),
            thumb_pad_offset_m: Some([-0.002, 0.002]),
            thumb_pad_tilt_rad: Some([-0.2, 0.2]),
            thumb_pad_friction: Some([0.5, 1.2]),
            plant_routing_radii_scale: Some([0.9, 1.1]),
            plant_tendon_stiffness_scale: Some([0.7, 1.3]),
            plant_pretension_scale: Some([0.8, 1.2]),
            ..old_ranges()
        }
    }

    fn field_of(e: CoreError) -> String {
        match e {
            CoreError::InvalidParameter { field, .. } => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn randomize_sample_with_consumes_the_same_numbers_with_conditions_on() {
        let p = SimParams::default();
        for seed in 0..20 {
            let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(seed), ChaCha8Rng::seed_from_u64(seed));
            let ea = old_ranges().sample_with(&p, &mut a);
            let eb = all_ranges().sample_with(&p, &mut b);
            assert_eq!(ea, eb, "sample_with draws no condition");
            assert!(a == b, "the rng a task draws from afterwards is in the same state");
            // `sample` = `sample_with` on stream 0, then the conditions: the old fields as before.
            let c = all_ranges().sample(&p, seed);
            assert_eq!(
                EpisodeConfig {
                    object: ObjectParams { yaw_rad: 0.0, ..c.object },
                    thumb_pad: ea.thumb_pad,
                    plant_error: ea.plant_error,
                    ..c
                },
                ea
            );
        }
    }

    #[test]
    fn randomize_defaults_leave_every_condition_nominal() {
        let p = SimParams::default();
        let nominal = EpisodeConfig::nominal(&p);
        assert_eq!(RandomizationParams::default().sample(&p, 3), nominal);
        let e = old_ranges().sample(&p, 3);
        assert_eq!(
            (e.object.yaw_rad, e.thumb_pad, e.plant_error),
            (0.0, PadPose::nominal(&p.scene), PlantError::default())
        );
        assert_eq!(
            nominal.thumb_pad,
            PadPose { offset_m: [0.0; 3], tilt_rad: [0.0; 2], friction: p.scene.thumb_pad_friction }
        );
        // Applying the nominal episode changes no parameter.
        assert_eq!(nominal.apply(&p), p);
        assert_eq!(PlantError::default().apply(&p), p);
    }

    #[test]
    fn randomize_same_seed_same_conditions_different_seeds_differ() {
        let p = SimParams::default();
        let r = all_ranges();
        let (a, b, c) = (r.sample(&p, 11), r.sample(&p, 11), r.sample(&p, 12));
        assert_eq!(a, b);
        assert_ne!(a.object.yaw_rad, c.object.yaw_rad);
        assert_ne!(a.thumb_pad.offset_m, c.thumb_pad.offset_m);
        assert_ne!(a.thumb_pad.tilt_rad, c.thumb_pad.tilt_rad);
        assert_ne!(a.thumb_pad.friction, c.thumb_pad.friction);
        assert_ne!(a.plant_error.routing_radii_scale, c.plant_error.routing_radii_scale);
        assert_ne!(a.plant_error.tendon_stiffness_scale, c.plant_error.tendon_stiffness_scale);
        assert_ne!(a.plant_error.pretension_scale, c.plant_error.pretension_scale);
        // Within their ranges, each component drawn independently.
        for seed in 0..50 {
            let e = r.sample(&p, seed);
            assert!(e.object.yaw_rad.abs() <= 0.5);
            assert!(e.thumb_pad.offset_m.iter().all(|v| v.abs() <= 0.002));
            assert!(e.thumb_pad.tilt_rad.iter().all(|v| v.abs() <= 0.2));
            assert!((0.5..=1.2).contains(&e.thumb_pad.friction));
            assert!(e.plant_error.routing_radii_scale.iter().all(|v| (0.9..=1.1).contains(v)));
            assert!((0.7..=1.3).contains(&e.plant_error.tendon_stiffness_scale));
            assert!((0.8..=1.2).contains(&e.plant_error.pretension_scale));
            e.plant_error.validate().unwrap();
        }
        let e = r.sample(&p, 5);
        let [x, y, z] = e.thumb_pad.offset_m;
        assert!(x != y && y != z);
        let s = e.plant_error.routing_radii_scale;
        assert!(s.windows(2).all(|w| w[0] != w[1]));
    }

    #[test]
    fn randomize_enabling_one_condition_changes_no_other_draw() {
        let p = SimParams::default();
        let base = old_ranges();
        let pad = RandomizationParams {
            thumb_pad_offset_m: Some([-0.002, 0.002]),
            thumb_pad_tilt_rad: Some([-0.2, 0.2]),
            ..base.clone()
        };
        let with_yaw = RandomizationParams { object_yaw_rad: Some([-0.5, 0.5]), ..pad.clone() };
        for seed in 0..20 {
            let (a, b) = (pad.sample(&p, seed), with_yaw.sample(&p, seed));
            assert_eq!(a.thumb_pad, b.thumb_pad, "the pad draws do not depend on the yaw");
            assert_eq!(
                EpisodeConfig { object: ObjectParams { yaw_rad: 0.0, ..b.object }, ..b },
                a,
                "nor does anything else"
            );
            assert_eq!(base.sample(&p, seed).object, a.object);
            // Each condition alone draws what it draws with all the others on.
            let all = all_ranges().sample(&p, seed);
            assert_eq!(b.object.yaw_rad, all.object.yaw_rad);
            assert_eq!(a.thumb_pad.tilt_rad, all.thumb_pad.tilt_rad);
            let stiff = RandomizationParams { plant_tendon_stiffness_scale: Some([0.7, 1.3]), ..Default::default() }
                .sample(&p, seed);
            assert_eq!(stiff.plant_error.tendon_stiffness_scale, all.plant_error.tendon_stiffness_scale);
        }
    }

    #[test]
    fn randomize_apply_writes_the_pad_into_the_scene() {
        let p = SimParams::default();
        let mut e = EpisodeConfig::nominal(&p);
        e.object.yaw_rad = 0.25;
        e.thumb_pad = PadPose { offset_m: [0.001, -0.002, 0.0005], tilt_rad: [0.1, -0.05], friction: 0.7 };
        let q = e.apply(&p);
        let top = p.scene.thumb_pad_top_m;
        assert_eq!(q.scene.thumb_pad_top_m, [top[0] + 0.001, top[1] - 0.002, top[2] + 0.0005]);
        assert_eq!(
            (q.scene.thumb_pad_tilt_rad, q.scene.thumb_pad_friction, q.scene.object.yaw_rad),
            ([0.1, -0.05], 0.7, 0.25)
        );
        q.validate().unwrap();
    }

    #[test]
    fn randomize_plant_error_scales_each_radius_and_a_custom_matrix_by_the_mean() {
        let p = SimParams::default();
        let e = PlantError {
            routing_radii_scale: [1.1, 0.9, 1.2, 0.8, 1.0],
            tendon_stiffness_scale: 0.5,
            pretension_scale: 0.75,
        };
        let q = e.apply(&p);
        let (r, r0) = (q.core.routing.radii, p.core.routing.radii);
        assert_eq!(
            [r.r1_m, r.r2_m, r.r3_m, r.r4_m, r.r5_m],
            [r0.r1_m * 1.1, r0.r2_m * 0.9, r0.r3_m * 1.2, r0.r4_m * 0.8, r0.r5_m]
        );
        assert_eq!(q.core.actuation.spring.stiffness_n_per_m, p.core.actuation.spring.stiffness_n_per_m * 0.5);
        assert_eq!(q.core.actuation.spring.progressive_n_per_m2, p.core.actuation.spring.progressive_n_per_m2 * 0.5);
        assert_eq!(q.core.tension.pretension_n, p.core.tension.pretension_n * 0.75);
        let mut c = p.clone();
        c.core.routing.custom_matrix_m = vec![vec![0.01, -0.02, 0.0, 0.005]; 2];
        let mean = (1.1 + 0.9 + 1.2 + 0.8 + 1.0) / 5.0;
        assert_eq!(
            e.apply(&c).core.routing.custom_matrix_m,
            vec![vec![0.01 * mean, -0.02 * mean, 0.0, 0.005 * mean]; 2]
        );
        let bad = PlantError { routing_radii_scale: [1.0, 1.0, 0.0, 1.0, 1.0], ..e };
        assert_eq!(field_of(bad.validate().unwrap_err()), "episode.plant_error.routing_radii_scale[2]");
        let bad = PlantError { pretension_scale: f64::NAN, ..e };
        assert_eq!(field_of(bad.validate().unwrap_err()), "episode.plant_error.pretension_scale");
    }

    #[test]
    fn randomize_validate_names_each_new_range() {
        type Set = fn(&mut RandomizationParams);
        let cases: [(&str, Set); 8] = [
            ("randomization.object_yaw_rad", |r| r.object_yaw_rad = Some([1.0, 0.0])),
            ("randomization.thumb_pad_offset_m", |r| r.thumb_pad_offset_m = Some([0.0, f64::NAN])),
            ("randomization.thumb_pad_tilt_rad", |r| r.thumb_pad_tilt_rad = Some([-0.1, 2.0])),
            ("randomization.thumb_pad_friction", |r| r.thumb_pad_friction = Some([0.0, 1.0])),
            ("randomization.plant_routing_radii_scale", |r| r.plant_routing_radii_scale = Some([-0.1, 1.0])),
            ("randomization.plant_tendon_stiffness_scale", |r| r.plant_tendon_stiffness_scale = Some([1.2, 1.1])),
            ("randomization.plant_pretension_scale", |r| r.plant_pretension_scale = Some([0.0, 0.0])),
            ("randomization.thumb_pad_tilt_rad", |r| r.thumb_pad_tilt_rad = Some([f64::NEG_INFINITY, 0.0])),
        ];
        for (field, set) in cases {
            let mut r = RandomizationParams::default();
            set(&mut r);
            assert_eq!(field_of(r.validate().unwrap_err()), field);
        }
        all_ranges().validate().unwrap();
    }

    #[test]
    fn randomize_episode_without_the_new_fields_still_parses() {
        let text = "tendon_stiffness_scale = 1.0\npretension_n = 25.0\nrouting_radii_scale = 1.0\n[object]\nshape = \"box\"\nsize_m = 0.011\n";
        let e: EpisodeConfig = toml::from_str(text).unwrap();
        assert_eq!((e.object.yaw_rad, e.thumb_pad, e.plant_error), (0.0, PadPose::default(), PlantError::default()));
        let all = all_ranges().sample(&SimParams::default(), 1);
        assert_eq!(toml::from_str::<EpisodeConfig>(&toml::to_string(&all).unwrap()).unwrap(), all);
    }
}
