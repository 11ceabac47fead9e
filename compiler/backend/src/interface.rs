//! `rtsl build --target interface`: the contract a scene or engine loads a
//! compiled shader through (schema `rtsl.interface/1`, docs/json.md).

use serde::Serialize;

use rtsl_ir::Program;

use crate::plan::{Attribute, Interpolant, Plan, Texture, Uniform};

pub const SCHEMA: &str = "rtsl.interface/1";

#[derive(Serialize)]
pub struct Interface<'a> {
    pub schema: &'static str,
    pub shader: &'a str,
    pub attributes: &'a [Attribute],
    pub uniform_block: UniformBlock<'a>,
    pub textures: &'a [Texture],
    pub interpolants: &'a [Interpolant],
    pub lights: Vec<LightOut<'a>>,
    /// Uniforms the host program computes each draw, with their IR.
    pub host_values: Vec<HostValue>,
}

#[derive(Serialize)]
pub struct UniformBlock<'a> {
    pub group: u32,
    pub binding: u32,
    pub size: u32,
    pub fields: &'a [Uniform],
}

#[derive(Serialize)]
pub struct LightOut<'a> {
    pub shader: &'a str,
    pub position: [f64; 4],
    pub parameters: Vec<LightParam<'a>>,
}

#[derive(Serialize)]
pub struct LightParam<'a> {
    pub name: &'a str,
    #[serde(rename = "type")]
    pub ty: &'static str,
    pub initial: &'a [f64],
}

#[derive(Serialize)]
pub struct HostValue {
    pub uniform: String,
    pub node: u32,
}

pub fn interface<'a>(p: &'a Program, plan: &'a Plan) -> Interface<'a> {
    Interface {
        schema: SCHEMA,
        shader: &p.shader,
        attributes: &plan.attributes,
        uniform_block: UniformBlock { group: 0, binding: 0, size: plan.uniform_size, fields: &plan.uniforms },
        textures: &plan.textures,
        interpolants: &plan.interpolants,
        lights: p
            .lights
            .iter()
            .map(|l| LightOut {
                shader: &l.shader,
                position: l.position,
                parameters: l.params.iter().map(|(n, t, v)| LightParam { name: n, ty: t.name(), initial: v }).collect(),
            })
            .collect(),
        host_values: plan
            .uniforms
            .iter()
            .filter(|u| u.source == "host")
            .filter_map(|u| u.node.map(|h| HostValue { uniform: u.name.clone(), node: h.0 }))
            .collect(),
    }
}
