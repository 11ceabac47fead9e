//! One analysed document under its configuration: the analysis, the
//! bindings it was configured with, and (computed on first use) each
//! surface shader's lowered program and cost on the configured profile.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;

use rtsl_compiler::backend::cost::{Cost, Profile};
use rtsl_compiler::ir::Program;
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::project::{self, Config};
use rtsl_compiler::syntax::ast::FnId;
use rtsl_compiler::Reuse;
use rtsl_compiler::{Analysis, Diagnostic, Loader};

pub struct ShaderCost {
    pub shader: FnId,
    pub program: Program,
    pub cost: Cost,
    /// Its numerical hazards (published with the limits, offered as fixes).
    pub hazards: Vec<Diagnostic>,
}

/// A shader's program and cost, or the errors lowering found.
type Lowered = Result<Rc<ShaderCost>, Vec<Diagnostic>>;

pub struct Snapshot {
    pub a: Analysis,
    pub config: Config,
    /// The configured lights, or the default headlight (also when binding
    /// them failed: that is reported, and the file is still analysed).
    pub lights: Vec<LightBinding>,
    pub deformation: Option<FnId>,
    pub profile: Option<Profile>,
    /// Binding and configuration problems (not in the root file).
    pub setup: Vec<Diagnostic>,
    /// Each lowered shader's program and cost, or the errors lowering found.
    costs: RefCell<HashMap<FnId, Lowered>>,
}

impl Snapshot {
    /// Analyses `text`, reusing what the document's last analysis kept
    /// when given (and renewing them).
    pub fn new(path: &Path, text: String, loader: &dyn Loader, config: Config, reuse: Option<&mut Reuse>) -> Snapshot {
        let b = project::analyze_bound(path, text, loader, &config, reuse);
        let profile = rtsl_compiler::backend::cost::profile(&config.profile);
        Snapshot {
            a: b.analysis,
            lights: b.lights,
            deformation: b.deformation,
            profile,
            setup: b.setup,
            config,
            costs: RefCell::new(HashMap::new()),
        }
    }

    /// The surface shaders of the root file (none while it has errors or
    /// the profile is unknown: nothing is lowered then).
    pub fn surfaces(&self) -> Vec<FnId> {
        if self.profile.is_none() || self.a.errors() > 0 {
            return Vec::new();
        }
        self.a.root_surfaces()
    }

    /// One shader lowered with the configured bindings and measured
    /// (computed once; `None` when it does not lower).
    pub fn cost(&self, s: FnId) -> Option<Rc<ShaderCost>> {
        self.lowered(s)?.ok()
    }

    /// [`Snapshot::cost`], or the errors that kept the shader from lowering.
    fn lowered(&self, s: FnId) -> Option<Lowered> {
        if let Some(c) = self.costs.borrow().get(&s) {
            return Some(c.clone());
        }
        let prof = self.profile.as_ref()?;
        let c = self.a.lower_with(s, &self.lights, self.deformation).map(|program| {
            let (cost, _) = rtsl_compiler::backend::cost::measure(&program, prof, &self.a.sources);
            let hazards =
                rtsl_compiler::hazards::diagnostics(&self.a, &program, &rtsl_compiler::ir::range::language_input);
            Rc::new(ShaderCost { shader: s, program, cost, hazards })
        });
        self.costs.borrow_mut().insert(s, c.clone());
        Some(c)
    }

    /// Every surface shader of the root file, lowered and measured.
    pub fn costs(&self) -> Vec<Rc<ShaderCost>> {
        self.surfaces().into_iter().filter_map(|s| self.cost(s)).collect()
    }

    /// What compiling the shaders finds (as `rtsl check`): lowering errors,
    /// numerical hazards, limit and budget problems of the configured profile; `None` when
    /// `interrupted` says to stop (checked between shaders: lowering a large
    /// file's shaders must not hold up the editor's next request).
    pub fn limits(&self, interrupted: &mut dyn FnMut() -> bool) -> Option<Vec<Diagnostic>> {
        let Some(prof) = self.profile.as_ref() else { return Some(Vec::new()) };
        let mut out = Vec::new();
        for s in self.surfaces() {
            if !self.costs.borrow().contains_key(&s) && interrupted() {
                return None;
            }
            match self.lowered(s) {
                Some(Ok(c)) => {
                    let f = self.a.ast.function(c.shader);
                    out.extend(rtsl_compiler::review::problems(&c.cost, prof, &self.config.budgets, f));
                    out.extend(c.hazards.iter().cloned());
                }
                Some(Err(errors)) => out.extend(errors),
                None => {}
            }
        }
        rtsl_compiler::diagnostic::sort_and_dedup(&mut out);
        Some(out)
    }
}
