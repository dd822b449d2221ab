//! Marcher's core: formulas, quaternions, sphere tracing, normals, shading, the camera,
//! sampling and the per-pixel kernel. No I/O, no threads, no allocation per pixel.
#![warn(missing_docs)]

pub mod camera;
pub mod fractal;
pub mod lane;
pub mod march;
pub mod normal;
pub mod params;
pub mod pixel;
pub mod quat;
pub mod rotation;
pub mod sample;
pub mod scene;
pub mod shade;
pub mod simd;

pub use fractal::{FORMULAS, Fractal};
pub use pixel::{Kernel, PixelValue, Tile};
pub use scene::Scene;
