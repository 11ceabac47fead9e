//! Every corpus shader through the ARB assembly back ends, loaded into
//! Mesa (EGL, surfaceless, compatibility profile): the programs must load
//! without error and Mesa's counts must equal the ones the compiler reports.

use std::ffi::{c_char, c_void, CStr, CString};

use rtsl_compiler::backend::arb::{emit_arb, ArbCounts};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::ir::Program;

const EGL_PLATFORM_SURFACELESS_MESA: u32 = 0x31DD;
const EGL_RENDERABLE_TYPE: i32 = 0x3040;
const EGL_OPENGL_BIT: i32 = 0x0008;
const EGL_NONE: i32 = 0x3038;
const EGL_SURFACE_TYPE: i32 = 0x3033;
const EGL_PBUFFER_BIT: i32 = 0x0001;
const EGL_OPENGL_API: u32 = 0x30A2;
const EGL_CONTEXT_OPENGL_PROFILE_MASK: i32 = 0x30FD;
const EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT: i32 = 0x2;

const GL_VERTEX_PROGRAM_ARB: u32 = 0x8620;
const GL_FRAGMENT_PROGRAM_ARB: u32 = 0x8804;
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
const GL_RENDERER: u32 = 0x1F01;
const GL_VERSION: u32 = 0x1F02;

type Ptr = *mut c_void;

type GenPrograms = unsafe extern "C" fn(i32, *mut u32);
type BindProgram = unsafe extern "C" fn(u32, u32);
type ProgramString = unsafe extern "C" fn(u32, u32, i32, *const c_void);
type GetProgramiv = unsafe extern "C" fn(u32, u32, *mut i32);
type GetIntegerv = unsafe extern "C" fn(u32, *mut i32);
type GetString = unsafe extern "C" fn(u32) -> *const c_char;

struct Gl {
    _egl: libloading::Library,
    gen_programs: GenPrograms,
    bind_program: BindProgram,
    program_string: ProgramString,
    get_programiv: GetProgramiv,
    get_integerv: GetIntegerv,
    get_string: GetString,
}

const PACKAGES: &str = "the ARB check needs Mesa through EGL: install the Debian packages libegl1 and libgl1-mesa-dri";

/// Opens libEGL, makes a surfaceless compatibility-profile context current
/// and loads the ARB program entry points.
fn gl() -> Result<Gl, String> {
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
            _egl: egl,
        })
    }
}

impl Gl {
    fn string(&self, name: u32) -> String {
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
    fn load(&self, target: u32, src: &str) -> Result<ArbCounts, String> {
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

fn cases() -> Vec<(String, Program, rtsl_compiler::SourceMap)> {
    rtsl_tests::corpus_programs()
}

fn row(c: &ArbCounts) -> String {
    format!(
        "{:>4} {:>4} {:>4} {:>4} {:>4} {:>4}",
        c.instructions, c.alu_instructions, c.tex_instructions, c.tex_indirections, c.temporaries, c.parameters
    )
}

#[test]
fn arb_programs_load_into_mesa_with_our_counts() {
    let gl = gl().unwrap_or_else(|e| panic!("{PACKAGES} ({e})"));
    println!("Mesa: {} / {}", gl.string(GL_RENDERER), gl.string(GL_VERSION));
    println!(
        "{:<22} {:<5} {:<4} {:>29} | {:>29}",
        "shader", "stage", "", "ours: inst alu tex ind tmp par", "mesa: inst alu tex ind tmp par"
    );
    let mut failures = Vec::new();
    for (name, p, sources) in cases() {
        let plan = plan(&p);
        // The text users get from `rtsl build`, with `# file:line` comments.
        let files = rtsl_compiler::backend::artifacts(&p, &sources, rtsl_compiler::backend::Artifact::Arb);
        let progs = match emit_arb(&p, &plan) {
            Ok(x) => x,
            Err(e) => {
                failures.push(format!("{name}: not expressible in ARB: {e}"));
                continue;
            }
        };
        for (stage, target, src, ours) in [
            ("vp", GL_VERTEX_PROGRAM_ARB, &files[0].1, progs.vertex_counts),
            ("fp", GL_FRAGMENT_PROGRAM_ARB, &files[1].1, progs.fragment_counts),
        ] {
            match gl.load(target, src) {
                Err(e) => failures.push(format!("{name} {stage}: Mesa rejects the program: {e}\n{src}")),
                Ok(mesa) => {
                    println!("{name:<22} {stage:<5}      {:>29} | {:>29}", row(&ours), row(&mesa));
                    // Mesa 22.3's ARB parser never computes texture indirections: the
                    // query answers 0. Ours follow ARB_fragment_program issue 24; they
                    // must match any Mesa that does report them.
                    let comparable = ArbCounts {
                        tex_indirections: if mesa.tex_indirections == 0 { 0 } else { ours.tex_indirections },
                        ..ours
                    };
                    if mesa != comparable {
                        failures.push(format!("{name} {stage}: counts differ: ours {ours:?}, Mesa {mesa:?}\n{src}"));
                    }
                    if std::env::var_os("RTSL_ARB_DUMP").is_some() {
                        println!("{src}");
                    }
                    if name == "flame" && stage == "fp" {
                        println!(
                            "flame fragment program: {} ARB instructions ({} without END); the chapter reports 122 NV_fragment_program instructions",
                            ours.instructions,
                            ours.instructions - 1
                        );
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
