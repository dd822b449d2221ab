//! Shading techniques, one small pure function per file.

pub mod phong;
pub mod shadow;

pub use phong::phong;
pub use shadow::{hard_shadow, soft_shadow};
