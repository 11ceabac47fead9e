//! One analysed document under its configuration: the analysis, the
//! bindings it was configured with, and (computed on first use) each
//! surface shader's lowered program and cost on the configured profile.

use std::cell::OnceCell;
use std::path::Path;

use rtsl_compiler::binding::{bind_deformation, bind_lights};
use rtsl_compiler::cost::{Cost, Profile};
use rtsl_compiler::ir::build::LightBinding;
use rtsl_compiler::ir::Program;
use rtsl_compiler::syntax::ast::{FnId, FnKind};
use rtsl_compiler::{analyze, Analysis, Diagnostic, Loader};

use crate::config::Resolved;

pub struct ShaderCost {
    pub shader: FnId,
    pub program: Program,
    pub cost: Cost,
}

pub struct Snapshot {
    pub a: Analysis,
    pub config: Resolved,
    /// The configured lights, or the default headlight (also when binding
    /// them failed: that is reported, and the file is still analysed).
    pub lights: Vec<LightBinding>,
    pub deformation: Option<FnId>,
    pub profile: Option<Profile>,
    /// Binding and configuration problems (not in the root file).
    pub setup: Vec<Diagnostic>,
    costs: OnceCell<Vec<ShaderCost>>,
}

impl Snapshot {
    pub fn new(path: &Path, text: String, loader: &dyn Loader, config: Resolved) -> Snapshot {
        let mut a = analyze(path, text, loader, &config.options);
        let before = a.diagnostics.len();
        let lights = if config.lights.is_empty() { None } else { bind_lights(&mut a, &config.lights) };
        let deformation = config.deformation.as_deref().and_then(|d| bind_deformation(&mut a, "deformation", d));
        let setup = a.diagnostics.split_off(before);
        let profile = rtsl_compiler::cost::profile(&config.profile);
        Snapshot {
            a,
            lights: lights.unwrap_or_else(|| vec![LightBinding::default_light()]),
            deformation,
            profile,
            setup,
            config,
            costs: OnceCell::new(),
        }
    }

    /// Each surface shader of the root file, lowered with the configured
    /// bindings and measured (empty while the file has errors).
    pub fn costs(&self) -> &[ShaderCost] {
        self.costs.get_or_init(|| {
            let (Some(prof), 0) = (&self.profile, self.a.errors()) else { return Vec::new() };
            let mut out = Vec::new();
            for s in self.a.shaders(FnKind::SurfaceShader) {
                if self.a.ast.function(s).span.file != self.a.root {
                    continue;
                }
                let Ok(program) = self.a.lower_with(s, &self.lights, self.deformation) else { continue };
                let (cost, _) = rtsl_compiler::cost::measure(&program, prof, &self.a.sources);
                out.push(ShaderCost { shader: s, program, cost });
            }
            out
        })
    }

    /// Limit and budget problems of the configured profile.
    pub fn limits(&self) -> Vec<Diagnostic> {
        let Some(prof) = &self.profile else { return Vec::new() };
        let mut out = Vec::new();
        for c in self.costs() {
            let f = self.a.ast.function(c.shader);
            out.extend(rtsl_compiler::cost::problems(&c.cost, prof, &self.config.budgets, f));
        }
        out
    }
}
