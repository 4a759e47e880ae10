//! The second shape model: potential particles (docs/physics.md#the-potential-particle),
//! convex rounded polyhedra given by a potential function. Shape and its derivatives
//! (`shape`), mass properties by converged integration (`mass`), the grain as the kernel
//! sees it (`grain`), the minimax contact problem (`minimax`), particle–particle and
//! particle–wall geometry (`contact`, `wall_contact`), Newton's method on it from a warm start (`newton`) on particles whose faces are turned into the world once a solve (`placed`), checks of a shape given as data
//! (`validate`) and the model a world holds of them:
//! the grains, their contact stores, broad phase and contact pass (`model`).

pub mod contact;
pub mod grain;
pub mod mass;
pub mod minimax;
pub mod model;
pub mod newton;
pub mod placed;
pub mod shape;
pub mod validate;
pub mod wall_contact;

pub use contact::{Detection, detect};
pub use grain::{GrainError, PotentialGrain};
pub use mass::PotentialMass;
pub use minimax::{Minimax, NotConverged, Solver, Start, minimise_max, minimise_max_by};
pub use model::{DetectionStats, PassCounters, PotentialModel};
pub use shape::{Eval, Plane, Posed, PotentialError, PotentialShape};
pub use validate::InvalidShape;
