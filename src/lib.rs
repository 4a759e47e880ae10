pub mod dem;
pub mod measure;
