//! The peer tools the back ends' output is checked with: naga (WGSL),
//! glslangValidator (GLSL) and Mesa's ARB program parser (through EGL,
//! surfaceless, compatibility profile).

use std::ffi::{c_char, c_void, CStr, CString};
use std::process::Command;

use rtsl_compiler::backend::arb::ArbCounts;
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::numerics::{Filter, Sampler, Texture, Wrap};

/// Panics unless naga parses and validates `src`.
pub fn validate_wgsl(name: &str, src: &str) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: WGSL does not parse:\n{}\n{src}", e.emit_to_string(src)));
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
    if let Err(e) = v.validate(&module) {
        panic!("{name}: WGSL does not validate:\n{}\n{src}", e.emit_to_string(src));
    }
}

/// Panics unless `glslangValidator -V` compiles `src` (`stage`: vert or frag).
pub fn validate_glsl(name: &str, stage: &str, src: &str) {
    if let Err(e) = glsl_check(name, stage, src) {
        panic!("{e}");
    }
}

/// `glslangValidator -V` on `src`: the tool's report when it fails.
pub fn glsl_check(name: &str, stage: &str, src: &str) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("rtsl-glsl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let path = dir.join(format!("{name}.{stage}"));
    std::fs::write(&path, src).map_err(|e| e.to_string())?;
    let out = Command::new("glslangValidator")
        .arg("-V")
        .arg(&path)
        .arg("-o")
        .arg(dir.join(format!("{name}.{stage}.spv")))
        .output()
        .expect("glslangValidator must be installed (scripts/test.sh installs glslang-tools)");
    if out.status.success() {
        return Ok(());
    }
    Err(format!("{name}.{stage}: glslangValidator failed:\n{}\n{src}", String::from_utf8_lossy(&out.stdout)))
}

/// [`glsl_check`] on many shaders, each distinct text once, on every core
/// (one glslangValidator process costs about 0.1 s): the failures.
pub fn glsl_check_all(shaders: &[(String, &str, String)]) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    let unique: Vec<&(String, &str, String)> = shaders.iter().filter(|(_, st, src)| seen.insert((*st, src))).collect();
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((name, stage, src)) = unique.get(i) else { break };
                if let Err(e) = glsl_check(name, stage, src) {
                    failures.lock().unwrap_or_else(|p| p.into_inner()).push(e);
                }
            });
        }
    });
    failures.into_inner().unwrap_or_else(|p| p.into_inner())
}

const EGL_PLATFORM_SURFACELESS_MESA: u32 = 0x31DD;
const EGL_RENDERABLE_TYPE: i32 = 0x3040;
const EGL_OPENGL_BIT: i32 = 0x0008;
const EGL_NONE: i32 = 0x3038;
const EGL_SURFACE_TYPE: i32 = 0x3033;
const EGL_PBUFFER_BIT: i32 = 0x0001;
const EGL_OPENGL_API: u32 = 0x30A2;
const EGL_CONTEXT_OPENGL_PROFILE_MASK: i32 = 0x30FD;
const EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT: i32 = 0x2;

pub const GL_VERTEX_PROGRAM_ARB: u32 = 0x8620;
pub const GL_FRAGMENT_PROGRAM_ARB: u32 = 0x8804;
const GL_PROGRAM_FORMAT_ASCII_ARB: u32 = 0x8875;
const GL_PROGRAM_ERROR_POSITION_ARB: u32 = 0x864B;
const GL_PROGRAM_ERROR_STRING_ARB: u32 = 0x8874;
const GL_PROGRAM_INSTRUCTIONS_ARB: u32 = 0x88A0;
const GL_PROGRAM_TEMPORARIES_ARB: u32 = 0x88A4;
const GL_PROGRAM_PARAMETERS_ARB: u32 = 0x88A8;
const GL_PROGRAM_ATTRIBUTES_ARB: u32 = 0x88AC;
const GL_PROGRAM_ALU_INSTRUCTIONS_ARB: u32 = 0x8805;
const GL_PROGRAM_TEX_INSTRUCTIONS_ARB: u32 = 0x8806;
const GL_PROGRAM_TEX_INDIRECTIONS_ARB: u32 = 0x8807;
pub const GL_RENDERER: u32 = 0x1F01;
pub const GL_VERSION: u32 = 0x1F02;

type Ptr = *mut c_void;

type GenPrograms = unsafe extern "C" fn(i32, *mut u32);
type BindProgram = unsafe extern "C" fn(u32, u32);
type ProgramString = unsafe extern "C" fn(u32, u32, i32, *const c_void);
type GetProgramiv = unsafe extern "C" fn(u32, u32, *mut i32);
type GetIntegerv = unsafe extern "C" fn(u32, *mut i32);
type GetString = unsafe extern "C" fn(u32) -> *const c_char;

/// The fixed-function entry points that draw one point into a 1×1 float
/// framebuffer with the bound ARB programs.
struct Draw {
    gen_framebuffers: unsafe extern "C" fn(i32, *mut u32),
    bind_framebuffer: unsafe extern "C" fn(u32, u32),
    gen_renderbuffers: unsafe extern "C" fn(i32, *mut u32),
    bind_renderbuffer: unsafe extern "C" fn(u32, u32),
    renderbuffer_storage: unsafe extern "C" fn(u32, u32, i32, i32),
    framebuffer_renderbuffer: unsafe extern "C" fn(u32, u32, u32, u32),
    viewport: unsafe extern "C" fn(i32, i32, i32, i32),
    clear: unsafe extern "C" fn(u32),
    enable: unsafe extern "C" fn(u32),
    program_local: unsafe extern "C" fn(u32, u32, *const f32),
    vertex_attrib: unsafe extern "C" fn(u32, *const f32),
    begin: unsafe extern "C" fn(u32),
    end: unsafe extern "C" fn(),
    read_pixels: unsafe extern "C" fn(i32, i32, i32, i32, u32, u32, *mut c_void),
    get_error: unsafe extern "C" fn() -> u32,
    active_texture: unsafe extern "C" fn(u32),
    gen_textures: unsafe extern "C" fn(i32, *mut u32),
    delete_textures: unsafe extern "C" fn(i32, *const u32),
    bind_texture: unsafe extern "C" fn(u32, u32),
    tex_parameteri: unsafe extern "C" fn(u32, u32, i32),
    tex_image_2d: unsafe extern "C" fn(u32, i32, i32, i32, i32, i32, u32, u32, *const c_void),
    tex_image_3d: unsafe extern "C" fn(u32, i32, i32, i32, i32, i32, i32, u32, u32, *const c_void),
}

pub struct Gl {
    _egl: libloading::Library,
    gen_programs: GenPrograms,
    bind_program: BindProgram,
    program_string: ProgramString,
    get_programiv: GetProgramiv,
    get_integerv: GetIntegerv,
    get_string: GetString,
    draw: Draw,
}

pub const MESA_PACKAGES: &str =
    "the ARB check needs Mesa through EGL: install the Debian packages libegl1 and libgl1-mesa-dri";

/// Opens libEGL, makes a surfaceless compatibility-profile context current
/// and loads the ARB program entry points.
// The `Draw` fields' types annotate each transmute.
#[allow(clippy::missing_transmute_annotations)]
pub fn gl() -> Result<Gl, String> {
    unsafe {
        let egl = libloading::Library::new("libEGL.so.1").map_err(|e| format!("libEGL.so.1: {e}"))?;
        let get_proc: libloading::Symbol<unsafe extern "C" fn(*const c_char) -> Ptr> =
            egl.get(b"eglGetProcAddress\0").map_err(|e| e.to_string())?;
        let get_proc = *get_proc;
        let proc_addr = |name: &str| -> Result<Ptr, String> {
            let c = CString::new(name).unwrap();
            let p = get_proc(c.as_ptr());
            if p.is_null() {
                Err(format!("eglGetProcAddress({name}) returned null"))
            } else {
                Ok(p)
            }
        };
        type GetPlatformDisplay = unsafe extern "C" fn(u32, Ptr, *const i32) -> Ptr;
        let get_display: GetPlatformDisplay = std::mem::transmute(proc_addr("eglGetPlatformDisplayEXT")?);
        let initialize: libloading::Symbol<unsafe extern "C" fn(Ptr, *mut i32, *mut i32) -> u32> =
            egl.get(b"eglInitialize\0").map_err(|e| e.to_string())?;
        let bind_api: libloading::Symbol<unsafe extern "C" fn(u32) -> u32> =
            egl.get(b"eglBindAPI\0").map_err(|e| e.to_string())?;
        let choose: libloading::Symbol<unsafe extern "C" fn(Ptr, *const i32, *mut Ptr, i32, *mut i32) -> u32> =
            egl.get(b"eglChooseConfig\0").map_err(|e| e.to_string())?;
        let create: libloading::Symbol<unsafe extern "C" fn(Ptr, Ptr, Ptr, *const i32) -> Ptr> =
            egl.get(b"eglCreateContext\0").map_err(|e| e.to_string())?;
        let make_current: libloading::Symbol<unsafe extern "C" fn(Ptr, Ptr, Ptr, Ptr) -> u32> =
            egl.get(b"eglMakeCurrent\0").map_err(|e| e.to_string())?;
        let dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, std::ptr::null_mut(), std::ptr::null());
        if dpy.is_null() {
            return Err("eglGetPlatformDisplayEXT(SURFACELESS_MESA) failed".into());
        }
        let (mut major, mut minor) = (0, 0);
        if initialize(dpy, &mut major, &mut minor) == 0 {
            return Err("eglInitialize failed".into());
        }
        if bind_api(EGL_OPENGL_API) == 0 {
            return Err("eglBindAPI(EGL_OPENGL_API) failed".into());
        }
        // Surfaceless displays have no window configs: ask for a pbuffer one.
        let attribs = [EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE];
        let mut config: Ptr = std::ptr::null_mut();
        let mut n = 0;
        if choose(dpy, attribs.as_ptr(), &mut config, 1, &mut n) == 0 || n < 1 {
            return Err("eglChooseConfig found no OpenGL config".into());
        }
        let ctx_attribs = [EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE];
        let ctx = create(dpy, config, std::ptr::null_mut(), ctx_attribs.as_ptr());
        if ctx.is_null() {
            return Err("eglCreateContext (compatibility profile) failed".into());
        }
        if make_current(dpy, std::ptr::null_mut(), std::ptr::null_mut(), ctx) == 0 {
            return Err("eglMakeCurrent without surfaces failed".into());
        }
        Ok(Gl {
            gen_programs: std::mem::transmute::<Ptr, GenPrograms>(proc_addr("glGenProgramsARB")?),
            bind_program: std::mem::transmute::<Ptr, BindProgram>(proc_addr("glBindProgramARB")?),
            program_string: std::mem::transmute::<Ptr, ProgramString>(proc_addr("glProgramStringARB")?),
            get_programiv: std::mem::transmute::<Ptr, GetProgramiv>(proc_addr("glGetProgramivARB")?),
            get_integerv: std::mem::transmute::<Ptr, GetIntegerv>(proc_addr("glGetIntegerv")?),
            get_string: std::mem::transmute::<Ptr, GetString>(proc_addr("glGetString")?),
            draw: Draw {
                gen_framebuffers: std::mem::transmute::<Ptr, _>(proc_addr("glGenFramebuffers")?),
                bind_framebuffer: std::mem::transmute::<Ptr, _>(proc_addr("glBindFramebuffer")?),
                gen_renderbuffers: std::mem::transmute::<Ptr, _>(proc_addr("glGenRenderbuffers")?),
                bind_renderbuffer: std::mem::transmute::<Ptr, _>(proc_addr("glBindRenderbuffer")?),
                renderbuffer_storage: std::mem::transmute::<Ptr, _>(proc_addr("glRenderbufferStorage")?),
                framebuffer_renderbuffer: std::mem::transmute::<Ptr, _>(proc_addr("glFramebufferRenderbuffer")?),
                viewport: std::mem::transmute::<Ptr, _>(proc_addr("glViewport")?),
                clear: std::mem::transmute::<Ptr, _>(proc_addr("glClear")?),
                enable: std::mem::transmute::<Ptr, _>(proc_addr("glEnable")?),
                program_local: std::mem::transmute::<Ptr, _>(proc_addr("glProgramLocalParameter4fvARB")?),
                vertex_attrib: std::mem::transmute::<Ptr, _>(proc_addr("glVertexAttrib4fvARB")?),
                begin: std::mem::transmute::<Ptr, _>(proc_addr("glBegin")?),
                end: std::mem::transmute::<Ptr, _>(proc_addr("glEnd")?),
                read_pixels: std::mem::transmute::<Ptr, _>(proc_addr("glReadPixels")?),
                get_error: std::mem::transmute::<Ptr, _>(proc_addr("glGetError")?),
                active_texture: std::mem::transmute::<Ptr, _>(proc_addr("glActiveTexture")?),
                gen_textures: std::mem::transmute::<Ptr, _>(proc_addr("glGenTextures")?),
                delete_textures: std::mem::transmute::<Ptr, _>(proc_addr("glDeleteTextures")?),
                bind_texture: std::mem::transmute::<Ptr, _>(proc_addr("glBindTexture")?),
                tex_parameteri: std::mem::transmute::<Ptr, _>(proc_addr("glTexParameteri")?),
                tex_image_2d: std::mem::transmute::<Ptr, _>(proc_addr("glTexImage2D")?),
                tex_image_3d: std::mem::transmute::<Ptr, _>(proc_addr("glTexImage3D")?),
            },
            _egl: egl,
        })
    }
}

impl Gl {
    /// Runs an ARB vertex and fragment program for one point into a 1×1
    /// `GL_RGBA32F` framebuffer: `locals` are both programs'
    /// `program.local[k]`, `attribs` the vertex attributes (attribute 0 last:
    /// it provokes the vertex), `textures[unit]` the texture bound to
    /// `texture[unit]` (uploaded as `GL_RGBA32F`, one level). The pixel read
    /// back.
    pub fn run_point(
        &self,
        vp: &str,
        fp: &str,
        locals: &[[f32; 4]],
        attribs: &[(u32, [f32; 4])],
        textures: &[(&Texture, &Sampler)],
    ) -> Result<[f32; 4], String> {
        const FRAMEBUFFER: u32 = 0x8D40;
        const RENDERBUFFER: u32 = 0x8D41;
        const RGBA32F: u32 = 0x8814;
        const COLOR_ATTACHMENT0: u32 = 0x8CE0;
        let d = &self.draw;
        self.load(GL_VERTEX_PROGRAM_ARB, vp)?;
        self.load(GL_FRAGMENT_PROGRAM_ARB, fp)?;
        unsafe {
            let (mut fb, mut rb) = (0, 0);
            (d.gen_framebuffers)(1, &mut fb);
            (d.bind_framebuffer)(FRAMEBUFFER, fb);
            (d.gen_renderbuffers)(1, &mut rb);
            (d.bind_renderbuffer)(RENDERBUFFER, rb);
            (d.renderbuffer_storage)(RENDERBUFFER, RGBA32F, 1, 1);
            (d.framebuffer_renderbuffer)(FRAMEBUFFER, COLOR_ATTACHMENT0, RENDERBUFFER, rb);
            (d.viewport)(0, 0, 1, 1);
            (d.clear)(0x4000);
            let names: Vec<u32> = textures.iter().enumerate().map(|(unit, (t, s))| self.upload(unit, t, s)).collect();
            (d.enable)(GL_VERTEX_PROGRAM_ARB);
            (d.enable)(GL_FRAGMENT_PROGRAM_ARB);
            // GL_TEXTURE_CUBE_MAP_SEAMLESS: the reference (and Vulkan) filter
            // across cube faces.
            (d.enable)(0x884F);
            for (k, v) in locals.iter().enumerate() {
                (d.program_local)(GL_VERTEX_PROGRAM_ARB, k as u32, v.as_ptr());
                (d.program_local)(GL_FRAGMENT_PROGRAM_ARB, k as u32, v.as_ptr());
            }
            (d.begin)(0);
            for (loc, v) in attribs.iter().filter(|(l, _)| *l != 0) {
                (d.vertex_attrib)(*loc, v.as_ptr());
            }
            let zero = attribs.iter().find(|(l, _)| *l == 0).map_or([0.0, 0.0, 0.0, 1.0], |a| a.1);
            (d.vertex_attrib)(0, zero.as_ptr());
            (d.end)();
            let mut px = [0f32; 4];
            (d.read_pixels)(0, 0, 1, 1, 0x1908, 0x1406, px.as_mut_ptr().cast());
            (d.delete_textures)(names.len() as i32, names.as_ptr());
            match (d.get_error)() {
                0 => Ok(px),
                e => Err(format!("GL error 0x{e:x}")),
            }
        }
    }

    /// Binds `tex` to texture unit `unit` with `sampler`'s state; its name.
    unsafe fn upload(&self, unit: usize, tex: &Texture, sampler: &Sampler) -> u32 {
        const RGBA32F: i32 = 0x8814;
        const RGBA: u32 = 0x1908;
        const FLOAT: u32 = 0x1406;
        let d = &self.draw;
        let target = match tex.dims {
            TexDim::D2 => 0x0DE1,
            TexDim::D3 => 0x806F,
            TexDim::Cube => 0x8513,
        };
        let mut name = 0;
        (d.active_texture)(0x84C0 + unit as u32);
        (d.gen_textures)(1, &mut name);
        (d.bind_texture)(target, name);
        let (w, h) = (tex.width as i32, tex.height as i32);
        match tex.dims {
            TexDim::D2 => (d.tex_image_2d)(target, 0, RGBA32F, w, h, 0, RGBA, FLOAT, tex.texels.as_ptr().cast()),
            TexDim::D3 => {
                (d.tex_image_3d)(target, 0, RGBA32F, w, h, tex.depth as i32, 0, RGBA, FLOAT, tex.texels.as_ptr().cast())
            }
            // Faces +X, -X, +Y, -Y, +Z, -Z, as GL numbers them.
            TexDim::Cube => {
                for (face, texels) in tex.texels.chunks((w * h) as usize).enumerate() {
                    (d.tex_image_2d)(0x8515 + face as u32, 0, RGBA32F, w, h, 0, RGBA, FLOAT, texels.as_ptr().cast());
                }
            }
        }
        let filter = match sampler.filter {
            Filter::Nearest => 0x2600,
            Filter::Linear => 0x2601,
        };
        let wrap = |w: Wrap| match w {
            Wrap::Repeat => 0x2901,
            Wrap::ClampToEdge => 0x812F,
            Wrap::MirroredRepeat => 0x8370,
        };
        for (pname, value) in [
            (0x2800, filter),
            (0x2801, filter),
            (0x813D, 0), // GL_TEXTURE_MAX_LEVEL: one level, complete without mipmaps
            (0x2802, wrap(sampler.wrap_s)),
            (0x2803, wrap(sampler.wrap_t)),
            (0x8072, wrap(sampler.wrap_r)),
        ] {
            (d.tex_parameteri)(target, pname, value);
        }
        name
    }

    pub fn string(&self, name: u32) -> String {
        unsafe {
            let p = (self.get_string)(name);
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        }
    }

    /// Loads a program; Mesa's counts, or the error string and position.
    pub fn load(&self, target: u32, src: &str) -> Result<ArbCounts, String> {
        unsafe {
            let mut id = 0;
            (self.gen_programs)(1, &mut id);
            (self.bind_program)(target, id);
            (self.program_string)(target, GL_PROGRAM_FORMAT_ASCII_ARB, src.len() as i32, src.as_ptr().cast());
            let mut pos = 0;
            (self.get_integerv)(GL_PROGRAM_ERROR_POSITION_ARB, &mut pos);
            if pos != -1 {
                return Err(format!("error at {pos}: {}", self.string(GL_PROGRAM_ERROR_STRING_ARB)));
            }
            let q = |pname: u32| {
                let mut v = -7;
                (self.get_programiv)(target, pname, &mut v);
                v as u32
            };
            let fp = target == GL_FRAGMENT_PROGRAM_ARB;
            Ok(ArbCounts {
                instructions: q(GL_PROGRAM_INSTRUCTIONS_ARB),
                alu_instructions: if fp { q(GL_PROGRAM_ALU_INSTRUCTIONS_ARB) } else { 0 },
                tex_instructions: if fp { q(GL_PROGRAM_TEX_INSTRUCTIONS_ARB) } else { 0 },
                tex_indirections: if fp { q(GL_PROGRAM_TEX_INDIRECTIONS_ARB) } else { 0 },
                temporaries: q(GL_PROGRAM_TEMPORARIES_ARB),
                parameters: q(GL_PROGRAM_PARAMETERS_ARB),
                attributes: q(GL_PROGRAM_ATTRIBUTES_ARB),
            })
        }
    }
}
