//! Measurements of a state (docs/physics.md#measurements), on a plain [`Snapshot`].

pub mod aor;
pub mod coordination;
pub mod delaunay;
pub mod direct_count;
pub mod error;
pub mod jgs;
pub mod measurements;
pub mod particles;
pub mod settings;
pub mod snapshot;
pub mod state_file;
pub mod stress;
pub mod subvolume;
pub mod surface;
pub mod tetrahedra;
pub mod void_ratio;

pub use aor::{LinearFit, QuadraticFit, ScanEntry, Window, linear_fit, quadratic_fit, scan_x_max};
pub use coordination::{Coordination, coordination, rattlers};
pub use delaunay::{delaunay_tetrahedra, delaunay_volume, tetrahedron_volume};
pub use direct_count::{CrossCheck, CubeCount, central_cube_count, cross_check, surface_height};
pub use error::MeasureError;
pub use jgs::{highest_point, jgs_angle_deg};
pub use measurements::{Measurements, measure_heap};
pub use settings::{MeasureSettings, StateKind};
pub use snapshot::Snapshot;
pub use state_file::{ReadStateError, read_state};
pub use stress::{StressState, phi_mob_deg, stress_state};
pub use subvolume::{SubVolume, SubVolumeResult, SubVolumeShape, subvolume_void_ratio};
pub use surface::{SurfacePoint, interval_count, outer_surface, x_tilde, x_tilde_box};
pub use tetrahedra::{TetrahedraResult, point_in_tetrahedron, tetrahedra_void_ratio};
pub use void_ratio::reference_void_ratio;
