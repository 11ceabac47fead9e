//! The renderer on wgpu, and its CPU reference.
//!
//! A [`scene::Scene`] (from a scene file, or a bare shader on the default
//! scene) is cut into the [`frame::Draw`]s of one moment; [`gpu::Renderer`]
//! draws them with the compiler's WGSL, [`cpu::render`] with the IR
//! interpreter, rasterising the same triangles the same way. The golden
//! tests compare the two. [`headless::Headless`] runs a program for one
//! pixel (the differential tests' GPU oracle).

pub mod cpu;
pub mod device;
pub mod frame;
pub mod gpu;
pub mod headless;
pub mod image;
pub mod math;
pub mod mesh;
pub mod packing;
pub mod rng;
pub mod scene;
pub mod texgen;
