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
