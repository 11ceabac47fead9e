//! One frame of a scene as both renderers draw it: per object, the mesh of
//! that moment, the program's inputs (parameters, the predefined matrices
//! from camera and object, the lights in eye space, the viewport), the host
//! program's values computed on the CPU with the reference numerics, and
//! which scene texture each texture unit reads.

use std::sync::Arc;

use rtsl_compiler::ir::eval::{Inputs, Stages};
use rtsl_compiler::ir::numerics::{Matrix, Precision, Value};
use rtsl_compiler::ir::{Input, Level, Predefined, Program};

use crate::math::{self, Mat4};
use crate::mesh::Mesh;
use crate::scene::{Object, Scene, Shape, Source, Stream};

pub struct Draw<'s> {
    pub object: &'s Object,
    pub mesh: Arc<Mesh>,
    /// The per-draw inputs (vertex inputs are added per vertex).
    pub inputs: Inputs,
    pub stages: &'s Stages,
    /// Host values, by node: what fills the uniforms.
    pub host: Vec<Option<Value>>,
    /// Texture unit `i` (the value of a texref) reads scene texture `units[i]`.
    pub units: Vec<usize>,
    /// The program's per-vertex inputs the geometry feeds.
    per_vertex: Vec<Input>,
}

/// The camera's projection for a picture of `size`.
pub fn projection(scene: &Scene, size: [u32; 2]) -> Mat4 {
    let c = &scene.camera;
    math::perspective(c.fov, size[0] as f64 / size[1].max(1) as f64, c.near, c.far)
}

fn mat4(m: &Mat4) -> Value {
    Value::Matrix(Matrix::from_rows4(*m))
}

/// The draws of the frame at time `t`, in the scene's order, the host
/// programs run in `precision` (f32 for the GPU, whose uniforms are f32).
pub fn frame(scene: &Scene, t: f64, size: [u32; 2], precision: Precision) -> Result<Vec<Draw<'_>>, String> {
    let view = scene.camera.view(t);
    let proj = projection(scene, size);
    let mut draws = Vec::new();
    for object in &scene.objects {
        let p: &Program = &object.program;
        let model = object.model(t);
        let modelview = math::mul(&view, &model);
        let mv3 = math::upper3(&modelview);
        let inv3 = math::inverse_transpose3(&mv3)
            .ok_or_else(|| format!("object `{}`: its transform is singular (a zero scale?)", object.name))?;
        let (mesh, spacing) = match &object.shape {
            Shape::Mesh(m) => (m.clone(), 0.0),
            Shape::Slices { count, .. } => {
                // Towards the eye, in object space.
                let inv = math::invert(&modelview)
                    .ok_or_else(|| format!("object `{}`: its transform is singular", object.name))?;
                let eye = math::transform(&inv, [0.0, 0.0, 0.0, 1.0]);
                let (m, step) = Mesh::slices([eye[0], eye[1], eye[2]], *count);
                (Arc::new(m), step)
            }
        };
        let mut units = Vec::new();
        let mut params = Vec::with_capacity(object.params.len());
        for (source, (_, ty, _)) in object.params.iter().zip(&p.params) {
            params.push(match source {
                Some(Source::Value(v)) => *v,
                Some(Source::Time) => Value::scalar(t),
                Some(Source::Texture(i)) => {
                    units.push(*i);
                    Value::Texref(units.len() as u32 - 1)
                }
                Some(Source::VoxelsPerSlice) => {
                    let voxels = match object.shape {
                        Shape::Slices { voxels, .. } => voxels as f64,
                        Shape::Mesh(_) => 1.0,
                    };
                    Value::scalar(spacing * voxels / 2.0)
                }
                // Vertex streams are set per vertex; unread parameters
                // are never evaluated.
                Some(Source::Stream(_)) | None => Value::zero(*ty).unwrap_or(Value::scalar(0.0)),
            });
        }
        let mut inputs = Inputs {
            params,
            viewport: [size[0] as f64, size[1] as f64, 0.0, 0.0],
            light_params: object.light_params.clone(),
            ..Inputs::default()
        };
        let pre = &mut inputs.predefined;
        pre.insert(Predefined::ApiModelview, mat4(&modelview));
        pre.insert(Predefined::ApiProjection, mat4(&proj));
        pre.insert(Predefined::ApiMvp, mat4(&math::mul(&proj, &modelview)));
        pre.insert(Predefined::ApiModelview3, Value::Matrix(Matrix::from_rows3(mv3)));
        pre.insert(Predefined::ApiInvmodelview3, Value::Matrix(Matrix::from_rows3(inv3)));
        pre.insert(Predefined::ApiAmbient, Value::vector(&scene.ambient).unwrap_or(Value::scalar(0.0)));
        inputs.light_positions = (0..p.lights.len())
            .map(|l| match scene.lights.get(l).and_then(|s| s.position) {
                Some(pos) => math::transform(&view, pos),
                None => [0.0, 0.0, 0.0, 1.0],
            })
            .collect();
        let stages = &*object.stages;
        let host =
            stages.host(p, &inputs, precision).map_err(|e| format!("object `{}`: host program: {e}", object.name))?;
        let mut draw = Draw { object, mesh, inputs, stages, host, units, per_vertex: Vec::new() };
        draw.per_vertex = p
            .nodes
            .iter()
            .filter_map(|n| match &n.op {
                rtsl_compiler::ir::Op::Input(i) if n.stage == Level::Vertex && draw.attribute(i, 0).is_some() => {
                    Some(i.clone())
                }
                _ => None,
            })
            .collect();
        draws.push(draw);
    }
    Ok(draws)
}

/// The geometry stream a predefined attribute reads.
pub(crate) fn predefined_stream(pre: Predefined) -> Option<Stream> {
    Some(match pre {
        Predefined::ApiPosition => Stream::Position,
        Predefined::ApiNormal | Predefined::ApiObjnormal => Stream::Normal,
        Predefined::ApiBinormal | Predefined::ApiObjbinormal => Stream::Binormal,
        Predefined::ApiTangent => Stream::Tangent,
        Predefined::ApiColor => Stream::Color,
        Predefined::ApiTexcoord0
        | Predefined::ApiTexcoord1
        | Predefined::ApiTexcoord2
        | Predefined::ApiTexcoord3
        | Predefined::ApiTexcoord4
        | Predefined::ApiTexcoord5
        | Predefined::ApiTexcoord6
        | Predefined::ApiTexcoord7 => Stream::Uv,
        _ => return None,
    })
}

/// Vertex `i` of stream `s` of `mesh`, as four components.
pub(crate) fn stream(mesh: &Mesh, s: Stream, i: usize) -> [f64; 4] {
    let v3 = |v: &Vec<[f64; 3]>| {
        let x = v.get(i).copied().unwrap_or([0.0; 3]);
        [x[0], x[1], x[2], 0.0]
    };
    match s {
        Stream::Position => {
            let p = mesh.positions.get(i).copied().unwrap_or([0.0; 3]);
            [p[0], p[1], p[2], 1.0]
        }
        Stream::Normal => v3(&mesh.normals),
        Stream::Tangent => v3(&mesh.tangents),
        Stream::Binormal => v3(&mesh.binormals),
        Stream::Uv => {
            let uv = mesh.uvs.get(i).copied().unwrap_or([0.0; 2]);
            [uv[0], uv[1], 0.0, 1.0]
        }
        Stream::Color => [1.0; 4],
    }
}

fn sized(v: [f64; 4], n: usize) -> Value {
    Value::vector(&v[..n.clamp(1, 4)]).unwrap_or(Value::scalar(0.0))
}

impl Draw<'_> {
    /// The value of a per-vertex input at vertex `i`: the geometry the
    /// predefined attribute names, or the stream a parameter is mapped to.
    pub fn attribute(&self, input: &Input, i: usize) -> Option<Value> {
        let mesh = &self.mesh;
        match input {
            Input::Predefined(pre) => {
                let s = predefined_stream(*pre)?;
                let n = rtsl_compiler::ir::predefined::PREDEFINED[*pre as usize].ty.float_size()? as usize;
                Some(sized(stream(mesh, s, i), n))
            }
            Input::Param { index, .. } => {
                let (_, ty, _) = self.object.program.params.get(*index)?;
                match self.object.params.get(*index)? {
                    Some(Source::Stream(s)) => Some(sized(stream(mesh, *s, i), ty.float_size()? as usize)),
                    Some(Source::Value(v)) => Some(*v),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// The inputs of vertex `i`: the draw's, with the attributes of that vertex.
    pub fn vertex_inputs(&self, i: usize) -> Inputs {
        let mut inputs = self.inputs.clone();
        for input in &self.per_vertex {
            if let Some(v) = self.attribute(input, i) {
                match input {
                    Input::Predefined(pre) => {
                        inputs.predefined.insert(*pre, v);
                    }
                    Input::Param { index, .. } => inputs.params[*index] = v,
                    _ => {}
                }
            }
        }
        inputs
    }

    /// Whether this draw reads the scene's packed-depth texture `tex`.
    pub fn reads(&self, tex: usize) -> bool {
        self.units.contains(&tex)
    }
}
