//! Planning: the constraints of eq. (2), the APF forces of eqs. (10)-(12), the decision of
//! eqs. (13)-(14) and the geodesic return field.

pub mod bailout;
pub mod constraints;
pub mod decision;
pub mod forces;
pub mod geodesic;
pub mod home_course;
pub mod move_context;
pub mod moves;
pub mod reach;
mod sweeps;
pub mod viable;

/// `n` discs of radius 1 to 8 at random on a `w` x `h` map: the dense, overlapping obstacle
/// fields the connectivity and distance tests run on.
#[cfg(test)]
pub(crate) fn random_discs(
    rng: &mut impl rand::Rng,
    w: u32,
    h: u32,
    n: usize,
) -> Vec<crate::world::Obstacle> {
    use rand::RngExt;
    (0..n)
        .map(|_| crate::world::Obstacle {
            centre: glam::DVec2::new(
                rng.random_range(0.0..f64::from(w)),
                rng.random_range(0.0..f64::from(h)),
            ),
            radius: rng.random_range(1.0..8.0),
        })
        .collect()
}
