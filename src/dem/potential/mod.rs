//! The second shape model: potential particles (docs/physics.md#the-potential-particle),
//! convex rounded polyhedra given by a potential function. Shape and its derivatives
//! (`shape`), mass properties by converged integration (`mass`), the grain as the kernel
//! sees it (`grain`), the minimax contact problem (`minimax`), particle–particle and
//! particle–wall geometry (`contact`, `wall_contact`) and the contact set that plugs into
//! `World` (`set`).

pub mod contact;
pub mod grain;
pub mod mass;
pub mod minimax;
pub mod set;
pub mod shape;
pub mod wall_contact;

pub use contact::{Detection, PairGeometry, detect};
pub use grain::{GrainError, PotentialGrain};
pub use mass::PotentialMass;
pub use minimax::{Minimax, NotConverged, Start, minimise_max};
pub use set::{DetectionStats, PotentialSet};
pub use shape::{Eval, Plane, Posed, PotentialError, PotentialShape};
