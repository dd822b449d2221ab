//! Shading techniques, one small pure function per file.

pub mod phong;
pub mod shadow;
pub mod texture;
pub mod trap;

pub use phong::{phong, phong_lanes};
pub use shadow::{hard_shadow, soft_shadow};
pub use texture::Texture;
pub use trap::{Trap, TrapColoring, cosine_palette};
