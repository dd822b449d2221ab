//! Shading techniques, one small pure function per file.

pub mod ao;
pub mod fog;
pub mod glow;
pub mod phong;
pub mod shadow;
pub mod trap;

pub use crate::palette::cosine_palette;
pub use crate::texture::Texture;
pub use phong::{phong, phong_lanes};
pub use shadow::{hard_shadow, soft_shadow};
pub use trap::{Trap, TrapColoring};
