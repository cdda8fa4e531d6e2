//! The random streams of an episode seed: every random quantity of an episode is drawn from its
//! own ChaCha8 stream of the seed, so that turning one condition on never changes another's
//! draws (nor the draws of Pinch-v1's default randomisation, on stream 0). This is the one
//! registry of those streams.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tendon_core::check::Range;

/// A stream of the episode seed. The numbers are part of every episode's identity: changing one
/// changes the episodes of every seed (bump the task's version).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The default randomisation, in order: object size, mass, friction, offset x and y, tendon
    /// stiffness scale, (a spare draw), the first target force.
    Scene = 0,
    /// Object yaw.
    ObjectYaw = 1,
    /// Thumb pad offset (x, y, z in that order).
    PadOffset = 2,
    /// Thumb pad tilts (about x, then y).
    PadTilt = 3,
    /// Thumb pad friction.
    PadFriction = 4,
    /// The plant's routing radii R₁…R₅ (in that order).
    PlantRouting = 5,
    /// The plant's tendon stiffness.
    PlantStiffness = 6,
    /// The plant's pretension.
    PlantPretension = 7,
    /// The object's shape (from `object_shapes`).
    Shape = 100,
    /// The target force profile.
    ForceProfile = 101,
    /// Impulses on the object.
    Impulses = 102,
    /// Pulls on the object.
    Pulls = 103,
    /// Sensor noise scale, latencies and the noise samples' seed.
    Sensing = 104,
}

impl Stream {
    /// This stream of the episode `seed`.
    pub fn of(self, seed: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(self as u64);
        rng
    }
}

/// A uniform draw from [lo, hi] (lo, drawing nothing, when the range is a point).
pub fn draw_range(rng: &mut ChaCha8Rng, [lo, hi]: Range) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// A uniform count from [lo, hi] (lo, drawing nothing, when lo = hi).
pub fn draw_count(rng: &mut ChaCha8Rng, [lo, hi]: [u32; 2]) -> u32 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}
