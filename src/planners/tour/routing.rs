//! Which UAV captures which target, in which order: a min-max routing of the UAVs through the
//! targets' predicted positions, under each UAV's resource and its way home.
//!
//! A leg from a point at time t0 to target k ends at the earliest time t at which a UAV (one
//! cell along each axis per step) reaches within `reach` of k's predicted position at t, plus
//! the detour the obstacles force; its cost in resource is the octile length plus the detour.
//! A route is feasible while the resource it spends plus the cost of the way home from its last
//! capture stays within the UAV's budget. The plan maximises the number of targets captured,
//! then minimises the time of the last capture (the makespan), then the sum of the routes'
//! completion times: exactly, by dynamic programming over subsets, for up to [`EXACT_MAX`]
//! targets (each UAV's best order of every subset, then the best split of the targets between
//! the UAVs); by cheapest insertion beyond.

use crate::planners::distance::{octile, steps_between};
use glam::DVec2;

/// Up to this many targets the plan is exact (2^n subsets per UAV).
pub const EXACT_MAX: usize = 10;

/// A target as the planner predicts it: position as a function of mission time.
pub trait Predict {
    /// Predicted position at step `t` (fractional allowed).
    fn at(&self, t: f64) -> DVec2;
    /// A point standing for the target in detour estimates (its orbit's centre).
    fn anchor(&self) -> DVec2;
}

/// A UAV as the planner starts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UavStart {
    /// Position now.
    pub pos: DVec2,
    /// The current step.
    pub time: f64,
    /// Resource it may spend on captures and the way home.
    pub budget: f64,
}

/// One leg's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    /// Step of the capture.
    pub time: f64,
    /// Where (the target's predicted position then).
    pub pos: DVec2,
    /// Resource spent on the leg.
    pub cost: f64,
}

/// The plan: for each UAV (in the order given) its targets in order, with their capture times.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// Target indices per UAV, in capture order.
    pub routes: Vec<Vec<usize>>,
    /// Planned capture step of each route's targets.
    pub times: Vec<Vec<f64>>,
}

impl Plan {
    /// Planned step of the last capture (0 with none).
    pub fn makespan(&self) -> f64 {
        self.times.iter().flatten().copied().fold(0.0, f64::max)
    }

    /// Targets planned.
    pub fn count(&self) -> usize {
        self.routes.iter().map(Vec::len).sum()
    }
}

/// The routing problem of one re-plan.
pub struct Problem<'a, P: Predict> {
    /// The uncaptured targets.
    pub targets: &'a [P],
    /// The Searching UAVs.
    pub uavs: &'a [UavStart],
    /// Capture distance the legs aim for (within R_atk).
    pub reach: f64,
    /// Obstacle detour between two points (cells).
    pub detour: &'a dyn Fn(DVec2, DVec2) -> f64,
    /// Resource the way home from a point costs, the return rule's reserve included.
    pub home_cost: &'a dyn Fn(DVec2) -> f64,
}

impl<P: Predict> Problem<'_, P> {
    /// The leg from `from` at step `t0` to target `k`, with `detour` cells of detour.
    pub fn leg(&self, from: DVec2, t0: f64, k: usize, detour: f64) -> Leg {
        let target = &self.targets[k];
        let mut t = t0;
        for _ in 0..16 {
            let p = target.at(t);
            let next = t0 + (steps_between(from, p) + detour - self.reach).max(0.0);
            let done = (next - t).abs() < 0.25;
            t = next;
            if done {
                break;
            }
        }
        let t = t.ceil();
        let pos = target.at(t);
        Leg {
            time: t,
            pos,
            cost: octile(from, pos) + detour,
        }
    }

    /// The plan: exact up to [`EXACT_MAX`] targets, cheapest insertion beyond.
    pub fn solve(&self) -> Plan {
        if self.uavs.is_empty() || self.targets.is_empty() {
            return Plan {
                routes: vec![Vec::new(); self.uavs.len()],
                times: vec![Vec::new(); self.uavs.len()],
            };
        }
        if self.targets.len() <= EXACT_MAX {
            self.exact()
        } else {
            self.insertion()
        }
    }

    /// Simulate `route` for UAV `u`: capture times, or `None` when it breaks the budget.
    pub fn simulate(&self, u: usize, route: &[usize]) -> Option<Vec<f64>> {
        let s = self.uavs[u];
        let (mut pos, mut t, mut used) = (s.pos, s.time, 0.0);
        let mut from_anchor = s.pos;
        let mut times = Vec::with_capacity(route.len());
        for &k in route {
            let d = (self.detour)(from_anchor, self.targets[k].anchor());
            let leg = self.leg(pos, t, k, d);
            used += leg.cost;
            pos = leg.pos;
            t = leg.time;
            from_anchor = self.targets[k].anchor();
            times.push(t);
        }
        (route.is_empty() || used + (self.home_cost)(pos) <= s.budget).then_some(times)
    }

    /// Dynamic programming over subsets: for each UAV, the earliest completion of every subset
    /// of the targets (ending at each of them); then the split minimising (count, makespan,
    /// sum) over the UAVs.
    fn exact(&self) -> Plan {
        let n = self.targets.len();
        let full = 1usize << n;
        let anchors: Vec<DVec2> = self.targets.iter().map(Predict::anchor).collect();
        let tt: Vec<f64> = (0..n * n)
            .map(|i| (self.detour)(anchors[i / n], anchors[i % n]))
            .collect();
        // Per UAV: the best completion time of each subset (INF if infeasible), and its order.
        let mut best_time: Vec<Vec<f64>> = Vec::with_capacity(self.uavs.len());
        let mut best_route: Vec<Vec<Vec<usize>>> = Vec::with_capacity(self.uavs.len());
        for s in self.uavs {
            // State (S, j): time, position, resource used, predecessor.
            let mut time = vec![f64::INFINITY; full * n];
            let mut pos = vec![DVec2::ZERO; full * n];
            let mut used = vec![0.0; full * n];
            let mut prev = vec![u8::MAX; full * n];
            for (k, &anchor) in anchors.iter().enumerate() {
                let d = (self.detour)(s.pos, anchor);
                let leg = self.leg(s.pos, s.time, k, d);
                let i = (1 << k) * n + k;
                time[i] = leg.time;
                pos[i] = leg.pos;
                used[i] = leg.cost;
            }
            for set in 1..full {
                for j in 0..n {
                    let i = set * n + j;
                    if set & (1 << j) == 0 || !time[i].is_finite() {
                        continue;
                    }
                    // A state whose resource cannot come home is dropped (and so its supersets
                    // through it).
                    if used[i] + (self.home_cost)(pos[i]) > s.budget {
                        time[i] = f64::INFINITY;
                        continue;
                    }
                    for k in 0..n {
                        if set & (1 << k) != 0 {
                            continue;
                        }
                        let leg = self.leg(pos[i], time[i], k, tt[j * n + k]);
                        let ni = (set | (1 << k)) * n + k;
                        if leg.time < time[ni] {
                            time[ni] = leg.time;
                            pos[ni] = leg.pos;
                            used[ni] = used[i] + leg.cost;
                            prev[ni] = j as u8;
                        }
                    }
                }
            }
            let mut bt = vec![f64::INFINITY; full];
            let mut br = vec![Vec::new(); full];
            bt[0] = 0.0;
            for set in 1..full {
                let end = (0..n)
                    .filter(|&j| set & (1 << j) != 0)
                    .filter(|&j| time[set * n + j].is_finite())
                    .min_by(|&a, &b| time[set * n + a].total_cmp(&time[set * n + b]));
                if let Some(j) = end {
                    bt[set] = time[set * n + j];
                    let mut route = Vec::new();
                    let (mut cur, mut last) = (set, j);
                    loop {
                        route.push(last);
                        let p = prev[cur * n + last];
                        cur &= !(1 << last);
                        if p == u8::MAX {
                            break;
                        }
                        last = p as usize;
                    }
                    route.reverse();
                    br[set] = route;
                }
            }
            best_time.push(bt);
            best_route.push(br);
        }
        // Split: f_u(S) = min over A within S of (max(f_{u-1}(S \ A), t_u(A)), sum).
        type Value = (f64, f64);
        let better = |a: Value, b: Value| a.0 < b.0 || (a.0 == b.0 && a.1 < b.1);
        let mut f: Vec<Value> = best_time[0]
            .iter()
            .map(|&t| (t, if t.is_finite() { t } else { f64::INFINITY }))
            .collect();
        let mut choice: Vec<Vec<usize>> = vec![(0..full).collect()];
        for times in &best_time[1..] {
            let mut g = vec![(f64::INFINITY, f64::INFINITY); full];
            let mut pick = vec![0usize; full];
            for set in 0..full {
                // Every subset A of `set`, the empty one included.
                let mut a = set;
                loop {
                    let rest = f[set & !a];
                    let ta = times[a];
                    if rest.0.is_finite() && ta.is_finite() {
                        let v = (rest.0.max(ta), rest.1 + ta);
                        if better(v, g[set]) {
                            g[set] = v;
                            pick[set] = a;
                        }
                    }
                    if a == 0 {
                        break;
                    }
                    a = (a - 1) & set;
                }
            }
            f = g;
            choice.push(pick);
        }
        // The best feasible set: most targets, then the value.
        let chosen = (0..full)
            .filter(|&s| f[s].0.is_finite())
            .max_by(|&a, &b| {
                let (ca, cb) = (a.count_ones(), b.count_ones());
                ca.cmp(&cb).then_with(|| {
                    if better(f[a], f[b]) {
                        std::cmp::Ordering::Greater
                    } else if better(f[b], f[a]) {
                        std::cmp::Ordering::Less
                    } else {
                        b.cmp(&a)
                    }
                })
            })
            .unwrap_or(0);
        let mut routes = vec![Vec::new(); self.uavs.len()];
        let mut set = chosen;
        for u in (0..self.uavs.len()).rev() {
            let a = if u == 0 { set } else { choice[u][set] };
            routes[u] = best_route[u][a].clone();
            set &= !a;
        }
        self.finish(routes)
    }

    /// Cheapest insertion: repeatedly insert the target whose best insertion (over every UAV
    /// and position) gives the smallest (makespan, sum), while one fits the budgets.
    fn insertion(&self) -> Plan {
        let n = self.targets.len();
        let mut routes: Vec<Vec<usize>> = vec![Vec::new(); self.uavs.len()];
        let mut done: Vec<f64> = vec![0.0; self.uavs.len()];
        let mut left: Vec<usize> = (0..n).collect();
        while !left.is_empty() {
            // ((makespan, sum), index in `left`, UAV, position, the UAV's new completion).
            type Insertion = ((f64, f64), usize, usize, usize, f64);
            let mut best: Option<Insertion> = None;
            for (li, &k) in left.iter().enumerate() {
                for u in 0..self.uavs.len() {
                    for at in 0..=routes[u].len() {
                        let mut r = routes[u].clone();
                        r.insert(at, k);
                        let Some(times) = self.simulate(u, &r) else {
                            continue;
                        };
                        let end = times.last().copied().unwrap_or(0.0);
                        let span = done
                            .iter()
                            .enumerate()
                            .map(|(v, &d)| if v == u { end } else { d })
                            .fold(0.0, f64::max);
                        let sum: f64 = done.iter().sum::<f64>() - done[u] + end;
                        let key = (span, sum);
                        if best.is_none_or(|(b, ..)| key.0 < b.0 || (key.0 == b.0 && key.1 < b.1)) {
                            best = Some((key, li, u, at, end));
                        }
                    }
                }
            }
            let Some((_, li, u, at, end)) = best else {
                break;
            };
            let k = left.remove(li);
            routes[u].insert(at, k);
            done[u] = end;
        }
        self.finish(routes)
    }

    fn finish(&self, routes: Vec<Vec<usize>>) -> Plan {
        let times = routes
            .iter()
            .enumerate()
            .map(|(u, r)| {
                self.simulate(u, r)
                    .unwrap_or_else(|| vec![f64::INFINITY; r.len()])
            })
            .collect();
        Plan { routes, times }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A target standing still.
    struct Still(DVec2);

    impl Predict for Still {
        fn at(&self, _: f64) -> DVec2 {
            self.0
        }
        fn anchor(&self) -> DVec2 {
            self.0
        }
    }

    /// A target moving at constant velocity.
    struct Moving(DVec2, DVec2);

    impl Predict for Moving {
        fn at(&self, t: f64) -> DVec2 {
            self.0 + self.1 * t
        }
        fn anchor(&self) -> DVec2 {
            self.0
        }
    }

    fn problem<'a, P: Predict>(targets: &'a [P], uavs: &'a [UavStart]) -> Problem<'a, P> {
        Problem {
            targets,
            uavs,
            reach: 0.0,
            detour: &|_, _| 0.0,
            home_cost: &|_| 0.0,
        }
    }

    #[test]
    fn a_leg_to_a_moving_target_meets_it() {
        let t = [Moving(DVec2::new(100.0, 0.0), DVec2::new(0.5, 0.0))];
        let u = [UavStart {
            pos: DVec2::ZERO,
            time: 10.0,
            budget: 1e9,
        }];
        let leg = problem(&t, &u).leg(DVec2::ZERO, 10.0, 0, 0.0);
        // Chasing at 1 cell a step a target 105 ahead moving away at 0.5: 210 steps.
        assert_eq!(leg.time, 10.0 + 210.0);
        assert!((leg.pos.x - 210.0).abs() < 1.0, "{:?}", leg.pos);
        assert!((leg.cost - 210.0).abs() < 1.0);
    }

    #[test]
    fn the_exact_split_is_the_best_of_every_assignment() {
        // Two UAVs at opposite ends of a line of four targets: each takes its own side.
        let t: Vec<Still> = [10.0, 20.0, 80.0, 90.0]
            .iter()
            .map(|&x| Still(DVec2::new(x, 0.0)))
            .collect();
        let u = [
            UavStart {
                pos: DVec2::new(0.0, 0.0),
                time: 0.0,
                budget: 1e9,
            },
            UavStart {
                pos: DVec2::new(100.0, 0.0),
                time: 0.0,
                budget: 1e9,
            },
        ];
        let plan = problem(&t, &u).solve();
        assert_eq!(plan.routes, vec![vec![0, 1], vec![3, 2]]);
        assert_eq!(plan.makespan(), 20.0);
        // Brute force over the 2^4 assignments, each in its best order, agrees.
        let p = problem(&t, &u);
        let mut best = f64::INFINITY;
        for mask in 0..16usize {
            let a: Vec<usize> = (0..4).filter(|k| mask & (1 << k) != 0).collect();
            let b: Vec<usize> = (0..4).filter(|k| mask & (1 << k) == 0).collect();
            let span = |u: usize, r: &[usize]| {
                permutations(r)
                    .iter()
                    .map(|o| p.simulate(u, o).unwrap().last().copied().unwrap_or(0.0))
                    .fold(f64::INFINITY, f64::min)
            };
            best = best.min(span(0, &a).max(span(1, &b)));
        }
        assert_eq!(best, plan.makespan());
    }

    fn permutations(v: &[usize]) -> Vec<Vec<usize>> {
        if v.len() <= 1 {
            return vec![v.to_vec()];
        }
        let mut out = Vec::new();
        for i in 0..v.len() {
            let mut rest = v.to_vec();
            let x = rest.remove(i);
            for mut p in permutations(&rest) {
                p.insert(0, x);
                out.push(p);
            }
        }
        out
    }

    #[test]
    fn one_uav_takes_the_short_side_first_not_the_nearest_target() {
        // From 0, targets at 10, -15 and 40 on a line. Nearest first (10, -15, 40) ends at
        // 10 + 25 + 55 = 90; the short side first (-15, then 10 and 40 on the way) at
        // 15 + 25 + 30 = 70, the best of the six orders.
        let t: Vec<Still> = [10.0, -15.0, 40.0]
            .iter()
            .map(|&x| Still(DVec2::new(x, 0.0)))
            .collect();
        let u = [UavStart {
            pos: DVec2::ZERO,
            time: 0.0,
            budget: 1e9,
        }];
        let p = problem(&t, &u);
        assert_eq!(p.simulate(0, &[0, 1, 2]).unwrap(), vec![10.0, 35.0, 90.0]);
        let plan = p.solve();
        assert_eq!(plan.routes, vec![vec![1, 0, 2]]);
        assert_eq!(plan.times, vec![vec![15.0, 40.0, 70.0]]);
        // Cheapest insertion (beyond EXACT_MAX) does not: it takes 10, then -15 (35 before
        // 40), then 40 after them, the nearest-first order: why the plan is exact up to
        // EXACT_MAX.
        assert_eq!(p.insertion().routes, vec![vec![0, 1, 2]]);
    }

    #[test]
    fn a_budget_drops_the_targets_it_cannot_pay_for() {
        let t = [Still(DVec2::new(10.0, 0.0)), Still(DVec2::new(500.0, 0.0))];
        let u = [UavStart {
            pos: DVec2::ZERO,
            time: 0.0,
            budget: 100.0,
        }];
        let mut p = problem(&t, &u);
        let home = |q: DVec2| q.length();
        p.home_cost = &home;
        let plan = p.solve();
        assert_eq!(plan.routes, vec![vec![0]]);
        // Insertion (used beyond EXACT_MAX) honours the budget the same way.
        assert_eq!(p.insertion().routes, vec![vec![0]]);
    }
}
