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
