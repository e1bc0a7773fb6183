//! The state hash: a fingerprint of the whole dynamic state, for determinism checks.

use super::Cell;

/// FNV-1a 64-bit offset basis.
const FNV_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64-bit prime.
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a, 64 bit: a tiny, stable hash (std's hasher is not guaranteed stable across releases).
struct Fnv64(u64);

impl Fnv64 {
    fn new() -> Self {
        Self(FNV_OFFSET_BASIS)
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(FNV_PRIME);
        }
    }

    fn write_f32(&mut self, x: f32) {
        self.write(&x.to_bits().to_le_bytes());
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

impl Cell {
    /// A hash of the whole dynamic state (every body's pose and velocity bits, and the step):
    /// the same scene and binary give the same hash.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv64::new();
        h.write(&self.step.to_le_bytes());
        for (_, body) in self.world.bodies.iter() {
            let p = body.position();
            let (t, r) = (p.translation, p.rotation);
            for x in [t.x, t.y, t.z, r.x, r.y, r.z, r.w] {
                h.write_f32(x);
            }
            let v = body.linvel();
            let w = body.angvel();
            for x in [v.x, v.y, v.z, w.x, w.y, w.z] {
                h.write_f32(x);
            }
        }
        h.finish()
    }
}
