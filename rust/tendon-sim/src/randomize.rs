//! Seeded per-episode randomisation: one ChaCha8 stream per reset seed, no global RNG.

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tendon_core::CoreError;

use crate::params::{invalid, ObjectParams, ObjectShape, SimParams};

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
}

impl EpisodeConfig {
    /// The nominal episode of `params`.
    pub fn nominal(params: &SimParams) -> Self {
        Self { object: params.scene.object, tendon_stiffness_scale: 1.0, pretension_n: params.core.tension.pretension_n, routing_radii_scale: 1.0 }
    }

    /// `params` with this episode applied (validated by the caller).
    pub fn apply(&self, params: &SimParams) -> SimParams {
        let mut p = params.clone();
        p.scene.object = self.object;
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

impl RandomizationParams {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), CoreError> {
        check_range("randomization.object_size_m", &self.object_size_m)?;
        check_range("randomization.object_mass_kg", &self.object_mass_kg)?;
        check_range("randomization.object_friction", &self.object_friction)?;
        check_range("randomization.object_offset_m", &self.object_offset_m)?;
        check_range("randomization.tendon_stiffness_scale", &self.tendon_stiffness_scale)?;
        check_range("randomization.pretension_n", &self.pretension_n)?;
        check_range("randomization.routing_radii_scale", &self.routing_radii_scale)
    }

    /// Draws an episode from `seed` (the same seed always gives the same episode).
    pub fn sample(&self, params: &SimParams, seed: u64) -> EpisodeConfig {
        self.sample_with(params, &mut ChaCha8Rng::seed_from_u64(seed))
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
