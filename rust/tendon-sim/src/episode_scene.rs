//! The scene of one episode — object, thumb pad, tendon stiffness, the plant's model error —
//! and how it changes the nominal parameters. What an episode's scene is, is decided above the
//! physics (tendon-task draws it from a seed); the sim only builds it.

use serde::{Deserialize, Serialize};
use tendon_core::check::check_positive;
use tendon_core::CoreError;

use crate::params::{ObjectParams, SceneParams, SimParams};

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
    /// Checks that every scale is finite and > 0 (fields `scene.plant.*`).
    pub fn validate(&self) -> Result<(), CoreError> {
        for (i, v) in self.routing_radii_scale.iter().enumerate() {
            check_positive(&format!("scene.plant.routing_radii_scale[{i}]"), *v)?;
        }
        check_positive("scene.plant.tendon_stiffness_scale", self.tendon_stiffness_scale)?;
        check_positive("scene.plant.pretension_scale", self.pretension_scale)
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

/// The scene of one episode: what the physics varies from one episode to the next. A task
/// decides it (tendon-task draws it from a seed); [`crate::Sim::reset_with`] builds it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeScene {
    /// Object.
    pub object: ObjectParams,
    /// Tendon stiffness scale [1].
    pub tendon_stiffness_scale: f64,
    /// Pretension [N].
    pub pretension_n: f64,
    /// Routing radii scale [1].
    pub routing_radii_scale: f64,
    /// Thumb pad pose and friction (missing in JSON: the default scene's pad).
    #[serde(default, alias = "thumb_pad")]
    pub pad: PadPose,
    /// Model error of the plant alone (missing in JSON: none).
    #[serde(default, alias = "plant_error")]
    pub plant: PlantError,
}

impl EpisodeScene {
    /// The nominal episode of `params`.
    pub fn nominal(params: &SimParams) -> Self {
        Self {
            object: params.scene.object,
            tendon_stiffness_scale: 1.0,
            pretension_n: params.core.tension.pretension_n,
            routing_radii_scale: 1.0,
            pad: PadPose::nominal(&params.scene),
            plant: PlantError::default(),
        }
    }

    /// `params` with this episode applied (validated by the caller): the controller's and the
    /// scene's parameters; the plant's are `self.plant.apply` of these.
    pub fn apply(&self, params: &SimParams) -> SimParams {
        let mut p = params.clone();
        p.scene.object = self.object;
        for (top, d) in p.scene.thumb_pad_top_m.iter_mut().zip(self.pad.offset_m) {
            *top += d;
        }
        p.scene.thumb_pad_tilt_rad = self.pad.tilt_rad;
        p.scene.thumb_pad_friction = self.pad.friction;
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

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod tests {
    use super::*;

    fn field_of(e: CoreError) -> String {
        match e {
            CoreError::InvalidParameter { field, .. } => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn scene_nominal_changes_no_parameter() {
        let p = SimParams::default();
        let nominal = EpisodeScene::nominal(&p);
        assert_eq!(
            nominal.pad,
            PadPose { offset_m: [0.0; 3], tilt_rad: [0.0; 2], friction: p.scene.thumb_pad_friction }
        );
        assert_eq!(nominal.apply(&p), p);
        assert_eq!(PlantError::default().apply(&p), p);
    }

    #[test]
    fn scene_apply_writes_the_pad_into_the_scene() {
        let p = SimParams::default();
        let mut e = EpisodeScene::nominal(&p);
        e.object.yaw_rad = 0.25;
        e.pad = PadPose { offset_m: [0.001, -0.002, 0.0005], tilt_rad: [0.1, -0.05], friction: 0.7 };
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
    fn scene_plant_error_scales_each_radius_and_a_custom_matrix_by_the_mean() {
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
        assert_eq!(field_of(bad.validate().unwrap_err()), "scene.plant.routing_radii_scale[2]");
        let bad = PlantError { pretension_scale: f64::NAN, ..e };
        assert_eq!(field_of(bad.validate().unwrap_err()), "scene.plant.pretension_scale");
    }

    #[test]
    fn scene_episode_without_the_new_fields_still_parses() {
        let text = "tendon_stiffness_scale = 1.0\npretension_n = 25.0\nrouting_radii_scale = 1.0\n[object]\nshape = \"box\"\nsize_m = 0.011\n";
        let e: EpisodeScene = toml::from_str(text).unwrap();
        assert_eq!((e.object.yaw_rad, e.pad, e.plant), (0.0, PadPose::default(), PlantError::default()));
        let mut all = EpisodeScene::nominal(&SimParams::default());
        all.pad = PadPose { offset_m: [0.001, 0.0, -0.001], tilt_rad: [0.05, -0.02], friction: 0.9 };
        all.plant = PlantError {
            routing_radii_scale: [1.1, 0.9, 1.0, 1.05, 0.95],
            tendon_stiffness_scale: 0.8,
            pretension_scale: 1.2,
        };
        assert_eq!(toml::from_str::<EpisodeScene>(&toml::to_string(&all).unwrap()).unwrap(), all);
        // The names before 0.1 (thumb_pad, plant_error) still parse.
        let old = toml::to_string(&all).unwrap().replace("[pad]", "[thumb_pad]").replace("[plant]", "[plant_error]");
        assert_eq!(toml::from_str::<EpisodeScene>(&old).unwrap(), all);
    }
}
