pub mod cli;
pub mod dem;
pub mod measure;
