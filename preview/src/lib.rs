//! The renderer on wgpu. For now its core: [`headless::Headless`], a device
//! that runs a compiled program for one pixel (the GPU oracle of the
//! differential tests).

pub mod headless;
