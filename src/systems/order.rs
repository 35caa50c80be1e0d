//! Index order without bevy's `QueryIter::sort`, which builds a fresh `QueryState` (archetype
//! matching, bit sets) and two `Vec`s on every call: eleven such sorts a step cost a paper mission
//! more than its geodesic field did.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

/// The entities holding an index component `K` ([`crate::agents::UavId`],
/// [`crate::agents::TargetId`]), in ascending index order. The buffer belongs to the system and
/// is kept between steps, so once warm this allocates nothing. Indices are unique, so the order
/// is the one `QueryIter::sort::<&K>` gives.
#[derive(SystemParam)]
pub struct InIdOrder<'w, 's, K: Component + Ord + Copy> {
    ids: Query<'w, 's, (Entity, &'static K)>,
    buf: Local<'s, Vec<(K, Entity)>>,
}

impl<K: Component + Ord + Copy> InIdOrder<'_, '_, K> {
    /// (index, entity) pairs in ascending index order.
    pub fn entities(&mut self) -> &[(K, Entity)] {
        let buf = &mut *self.buf;
        buf.clear();
        buf.extend(self.ids.iter().map(|(e, k)| (*k, e)));
        buf.sort_unstable_by_key(|&(k, _)| k);
        buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::UavId;

    #[derive(Component)]
    struct Marker;

    #[derive(Resource, Default)]
    struct Seen(Vec<u32>);

    fn collect(mut order: InIdOrder<UavId>, mut seen: ResMut<Seen>) {
        seen.0 = order.entities().iter().map(|(k, _)| k.0).collect();
    }

    #[test]
    fn entities_come_in_index_order_whatever_the_spawn_order_and_archetype() {
        let mut world = World::new();
        world.init_resource::<Seen>();
        for id in [5, 2, 9, 0, 7] {
            world.spawn(UavId(id));
        }
        // Another archetype, and a spawn after the first run: table order is no longer index order.
        let moved = world.spawn(UavId(4)).id();
        world.entity_mut(moved).insert(Marker);
        let mut schedule = Schedule::default();
        schedule.add_systems(collect);
        schedule.run(&mut world);
        assert_eq!(world.resource::<Seen>().0, vec![0, 2, 4, 5, 7, 9]);
        world.spawn((UavId(1), Marker));
        schedule.run(&mut world);
        assert_eq!(world.resource::<Seen>().0, vec![0, 1, 2, 4, 5, 7, 9]);
    }
}
