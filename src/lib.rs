//! PointMassImpact: a point mass (a falling rock) hitting a rough plane, modelled with
//! normal and tangential spring-dashpots and a friction cap (Nishimura's rockfall paper),
//! as an FMI 2.0 co-simulation component.

pub mod fmi;
pub mod model;
