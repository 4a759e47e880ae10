//! aor-campaign: angle-of-repose DEM campaigns (see ARCHITECTURE.md).
pub mod bench;
pub mod calibrate;
pub mod campaign;
pub mod cli;
pub mod codec;
pub mod dem;
pub mod json_keys;
pub mod json_path;
pub mod measure;
pub mod plan;
pub mod report;
pub mod run;
pub mod scene;
pub mod serve;
pub mod smoke;
pub mod store;
pub mod verify;
