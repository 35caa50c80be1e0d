//! Seed derivation: every random stream is keyed by identity (seed, world, UAV), never by
//! thread, shard or completion order.

/// SplitMix64 finaliser: a bijective 64-bit mixer.
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of world `index` of a batch with base seed `base`.
pub fn world_seed(base: u64, index: u64) -> u64 {
    splitmix64(base ^ splitmix64(index.wrapping_add(0x5752_4C44))) // "WRLD"
}

/// Seed of world `world` of a batch pooling the base seeds `bases`, `per_base` worlds each:
/// world `w` is world `w % per_base` of base seed `bases[w / per_base]`, so a one-seed batch's
/// worlds are [`world_seed`]`(base, w)`, and the worlds of each base seed of a pooled batch are
/// those of the one-seed batch of that seed. The one formula of every batch's world seeds.
///
/// Panics if `bases` is empty, `per_base` is 0 or `world` is not below
/// `bases.len() * per_base`.
pub fn batch_world_seed(bases: &[u64], per_base: u32, world: u32) -> u64 {
    let (i, w) = (world / per_base, world % per_base);
    world_seed(bases[i as usize], u64::from(w))
}

/// Seed of UAV `uav`'s decision stream in the world with seed `world`.
pub fn uav_seed(world: u64, uav: u32) -> u64 {
    splitmix64(world ^ splitmix64(u64::from(uav).wrapping_add(0x5541_5600))) // "UAV"
}

/// Seed of the world generator for the world with seed `world`.
pub fn generator_seed(world: u64) -> u64 {
    splitmix64(world ^ 0x4745_4E00) // "GEN"
}

/// Seed of a named stream of the world with seed `world`: `tag` names the stream (four ASCII
/// letters, e.g. `b"MOTN"`), `index` the entity (a target, a UAV).
pub fn stream_seed(world: u64, tag: &[u8; 4], index: u64) -> u64 {
    let tag = u64::from(u32::from_be_bytes(*tag));
    splitmix64(world ^ splitmix64(tag.wrapping_mul(0x1_0000_0001) ^ splitmix64(index)))
}

/// A uniform draw in [0, 1) keyed by its identity alone (a world, a stream tag and up to three
/// indices such as a step, a UAV and a target): counter-based, so it depends on no order of
/// evaluation.
pub fn keyed_unit(world: u64, tag: &[u8; 4], a: u64, b: u64, c: u64) -> f64 {
    let h = splitmix64(stream_seed(world, tag, a) ^ splitmix64(b ^ splitmix64(c.wrapping_add(1))));
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw from `rng` (Box-Muller, with libm so it is the same everywhere).
pub fn normal(rng: &mut impl rand::Rng) -> f64 {
    use rand::RngExt;
    let u: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let v: f64 = rng.random();
    libm::sqrt(-2.0 * libm::log(u)) * libm::cos(std::f64::consts::TAU * v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_worlds_are_each_base_seeds_own() {
        // One base seed: the batch's world seeds as they always were.
        for w in 0..5 {
            assert_eq!(batch_world_seed(&[11], 5, w), world_seed(11, u64::from(w)));
        }
        // Worlds 0-2 of base 11, then worlds 0-2 of base 4242.
        let bases = [11, 4242];
        let got: Vec<u64> = (0..6).map(|w| batch_world_seed(&bases, 3, w)).collect();
        let want: Vec<u64> = [(11, 0), (11, 1), (11, 2), (4242, 0), (4242, 1), (4242, 2)]
            .iter()
            .map(|&(b, i)| world_seed(b, i))
            .collect();
        assert_eq!(got, want);
        assert_ne!(got[0], got[3]);
    }
}
