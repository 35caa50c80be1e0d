//! Planning: the constraints of eq. (2), the APF forces of eqs. (10)-(12), the decision of
//! eqs. (13)-(14) and the geodesic return field.

pub mod constraints;
pub mod decision;
pub mod forces;
pub mod geodesic;
pub mod moves;
pub mod reach;
mod sweeps;
