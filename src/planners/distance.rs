//! How far, for the planners that fly to goals (`lawnmower`, `tour`): the steps and the resource
//! between two points in open space, and the way home the return rule reckons with.

use crate::prepared::PreparedWorld;
use crate::scenario::ReturnPath;
use glam::{DVec2, IVec2};

/// Chebyshev distance: the steps a UAV needs between two points in open space (one cell along
/// each axis per step, diagonals included).
pub fn steps_between(a: DVec2, b: DVec2) -> f64 {
    let d = (a - b).abs();
    d.x.max(d.y)
}

/// Octile length: the resource a UAV spends between two points in open space (1 a straight
/// move, sqrt 2 a diagonal one).
pub fn octile(a: DVec2, b: DVec2) -> f64 {
    let d = (a - b).abs();
    let (mx, mn) = (d.x.max(d.y), d.x.min(d.y));
    mx + (std::f64::consts::SQRT_2 - 1.0) * mn
}

/// The distance home the return rule uses: the geodesic field G, or straight to the nearest
/// airport.
pub fn home_distance(w: &PreparedWorld, q: DVec2) -> f64 {
    let p = &w.params;
    let cell = IVec2::new(
        (q.x.floor() as i32).clamp(0, p.width as i32 - 1),
        (q.y.floor() as i32).clamp(0, p.height as i32 - 1),
    );
    if p.switches.return_path == ReturnPath::Geodesic
        && let Some(g) = &w.geodesic
    {
        return g.at(cell);
    }
    w.world
        .airports
        .iter()
        .map(|a| a.distance(q))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_across_and_four_up_take_four_steps_and_three_diagonals() {
        let (a, b) = (DVec2::new(1.0, 2.0), DVec2::new(4.0, 6.0));
        assert_eq!(steps_between(a, b), 4.0);
        assert_eq!(steps_between(b, a), 4.0);
        // Three diagonal moves (3 sqrt 2) and one straight one.
        let expect = 3.0 * std::f64::consts::SQRT_2 + 1.0;
        assert!((octile(a, b) - expect).abs() < 1e-12, "{}", octile(a, b));
        assert!((octile(b, a) - expect).abs() < 1e-12);
        // Along an axis both are the length.
        assert_eq!(octile(a, a + DVec2::new(0.0, -7.5)), 7.5);
    }

    #[test]
    fn the_way_home_is_straight_to_the_nearest_airport_without_the_geodesic() {
        let mut s = crate::scenario::Scenario::builtin("paper").unwrap();
        s.uavs.return_path = Some(ReturnPath::Straight);
        let w = PreparedWorld::new(&s, 7).unwrap();
        let a = w.world.airports[0];
        let q = a + DVec2::new(3.0, 4.0);
        let d = home_distance(&w, q);
        assert!(d <= 5.0 + 1e-12, "{d}");
        let nearest = w
            .world
            .airports
            .iter()
            .map(|x| x.distance(q))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(d, nearest);
    }
}
